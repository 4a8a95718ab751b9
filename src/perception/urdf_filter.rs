//! The robot's removal from a depth image as the paper's section V does it with
//! `realtime_urdf_filter` (its ref. [23]): the robot model is rendered at the joint state reported
//! with the frame into a depth buffer from the camera's (calibrated) pose, and every reading at or
//! within a depth tolerance of the rendered robot is dropped. Each part is rendered with its front
//! and back faces, so "of the robot" means inside a part along the pixel's ray (± the tolerance):
//! a reading in front of a part (the held object between the camera and a finger) stays, and so
//! does one beyond it, seen past the real part's edge where the inflated model covers the pixel.
//!
//! The model is never the simulator's geometry: each part is the convex hull of its mesh with
//! every face pushed out by at least a margin ([`FilterMesh::inflated_hull`]), as real filters
//! inflate their link shapes to absorb calibration error, joint-state lag and mixed pixels at the
//! silhouette. The depths are found by rasterising the hulls' triangles (a z-buffer per part,
//! nearest and farthest, with perspective-correct depth, triangles clipped at a near plane), not
//! by casting rays (`benches/perception.rs` times a whole frame).

use super::frame::CameraIntrinsics;
use super::raster::{clip_near, rasterise, PixelRect};
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use std::sync::Arc;

/// A convex, inflated stand-in for one robot part, in its link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterMesh {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

impl FilterMesh {
    /// The convex hull of `points` (parry's), simplified when it has more than
    /// [`MAX_HULL_VERTICES`] vertices ([`simplified`]: the margin grows by what the original hull
    /// stands beyond the simpler one, so it still contains it by the margin), with every vertex
    /// moved out along its faces' mean normal far enough that each face's plane moves out by at
    /// least the margin (at a vertex sharper than about 78° from its faces the move is capped at
    /// five margins). Errors: fewer than four points not in one plane, a negative or non-finite
    /// margin.
    pub fn inflated_hull(points: &[Point3<f64>], margin_m: f64) -> Result<Self> {
        if !(margin_m.is_finite() && margin_m >= 0.0) {
            return Err(Error::InvalidConfig(format!("the robot filter's margin ([perception] robot_margin_m) must be ≥ 0 m, got {margin_m}")));
        }
        let (vertices, triangles) = convex_hull(points)?;
        let (vertices, triangles, excess) = simplified(vertices, triangles)?;
        let margin_m = margin_m + excess;
        let face_normal = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            (b - a).cross(&(c - a)).try_normalize(1e-15)
        };
        // Each vertex moves along its angle-weighted pseudo-normal (independent of how the
        // hull's faces are cut into triangles).
        let mut sums = vec![Vector3::zeros(); vertices.len()];
        let normals: Vec<Option<Vector3<f64>>> = triangles.iter().map(face_normal).collect();
        for (t, n) in triangles.iter().zip(&normals) {
            let Some(n) = n else { continue };
            for corner in 0..3 {
                let [a, b, c] = [0, 1, 2].map(|k| vertices[t[(corner + k) % 3] as usize]);
                sums[t[corner] as usize] += n * (b - a).angle(&(c - a));
            }
        }
        let directions: Vec<Vector3<f64>> = sums.iter().map(|s| s.try_normalize(1e-12).unwrap_or_else(Vector3::zeros)).collect();
        // The smallest cosine between a vertex's direction and its faces' normals sets how far it
        // must move for every face through it to move out by the margin.
        let mut worst_cos = vec![1.0f64; vertices.len()];
        for (t, n) in triangles.iter().zip(&normals) {
            for &i in t {
                let cos = n.map_or(1.0, |n| n.dot(&directions[i as usize]));
                worst_cos[i as usize] = worst_cos[i as usize].min(cos);
            }
        }
        let vertices = vertices
            .iter()
            .zip(directions.iter().zip(&worst_cos))
            .map(|(v, (d, cos))| v + d * (margin_m / cos.max(0.2)))
            .collect();
        Ok(Self { vertices, triangles })
    }

    /// The hull's triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }
}

/// A hull with more vertices than this is simplified ([`simplified`]).
const MAX_HULL_VERTICES: usize = 256;

/// The voxel sides the simplification tries, coarsest first, metres: one hull vertex kept per
/// voxel.
const SIMPLIFY_VOXELS_M: [f64; 3] = [0.008, 0.004, 0.002];

/// How far the original hull may stand beyond a simplified one, metres (added to the margin).
const MAX_SIMPLIFY_EXCESS_M: f64 = 0.001;

/// parry's convex hull of `points`, refused with fewer than four faces.
fn convex_hull(points: &[Point3<f64>]) -> Result<(Vec<Point3<f64>>, Vec<[u32; 3]>)> {
    let (vertices, triangles) = parry3d_f64::transformation::try_convex_hull(points)
        .map_err(|e| Error::InvalidCloud(format!("a robot part has no convex hull: {e:?}")))?;
    if triangles.len() < 4 {
        return Err(Error::InvalidCloud(format!("a robot part's hull has {} faces; a solid needs 4", triangles.len())));
    }
    Ok((vertices, triangles))
}

/// A link mesh's hull has thousands of triangles (a smooth surface), each a rasterisation set-up
/// per frame for a few pixels. Above [`MAX_HULL_VERTICES`], the hull of one vertex per voxel
/// replaces it, at the coarsest of [`SIMPLIFY_VOXELS_M`] whose hull the original's vertices
/// stand beyond by at most [`MAX_SIMPLIFY_EXCESS_M`] (the answer's last value: its planes pushed
/// out by that, the simplified hull contains the original); the original when none does.
fn simplified(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Result<(Vec<Point3<f64>>, Vec<[u32; 3]>, f64)> {
    if vertices.len() <= MAX_HULL_VERTICES {
        return Ok((vertices, triangles, 0.0));
    }
    for size in SIMPLIFY_VOXELS_M {
        let voxel = |p: &Point3<f64>| [p.x, p.y, p.z].map(|c| (c / size).floor() as i64);
        let mut seen = std::collections::HashSet::new();
        let kept: Vec<Point3<f64>> = vertices.iter().filter(|p| seen.insert(voxel(p))).copied().collect();
        let Ok((fewer, faces)) = convex_hull(&kept) else { continue };
        let planes: Vec<(Vector3<f64>, f64)> = faces
            .iter()
            .filter_map(|t| {
                let [a, b, c] = t.map(|i| fewer[i as usize]);
                (b - a).cross(&(c - a)).try_normalize(1e-15).map(|n| (n, n.dot(&a.coords)))
            })
            .collect();
        let excess = vertices.iter().flat_map(|v| planes.iter().map(move |(n, d)| n.dot(&v.coords) - d)).fold(0.0f64, f64::max);
        if excess <= MAX_SIMPLIFY_EXCESS_M {
            return Ok((fewer, faces, excess));
        }
    }
    Ok((vertices, triangles, 0.0))
}

/// A filter mesh at one pose.
#[derive(Debug, Clone)]
pub struct PlacedFilterMesh {
    /// The part's inflated hull, link frame.
    pub mesh: Arc<FilterMesh>,
    /// Its link frame in the frame of the camera pose given to [`remove_robot_pixels`] (the
    /// robot base frame, typically).
    pub pose: Pose,
}

/// Drops (sets to 0) every reading of `depth` (raw units of `intrinsics`, row-major) that lies
/// inside one of the robot's parts as rendered from `camera_in_world`: between the part's front
/// and back faces along the pixel's ray, widened by `tolerance_m` on both sides. A reading in
/// front of a part (the held object between the camera and a finger) stays, and so does one
/// beyond it (seen past the real part's edge where the inflated hull covers the pixel). Returns
/// how many readings were dropped.
pub fn remove_robot_pixels(
    depth: &mut [u16],
    parts: &[PlacedFilterMesh],
    camera_in_world: &Pose,
    intrinsics: &CameraIntrinsics,
    tolerance_m: f64,
) -> usize {
    let width = intrinsics.width as usize;
    let world_in_camera = camera_in_world.inverse();
    let mut dropped = 0;
    let mut span = PartSpan::default();
    for part in parts {
        let to_camera = world_in_camera * part.pose;
        let corners: Vec<Point3<f64>> = part.mesh.vertices.iter().map(|v| to_camera * v).collect();
        let triangles: Vec<[Point3<f64>; 3]> = part
            .mesh
            .triangles
            .iter()
            .flat_map(|t| clip_near(&t.map(|i| corners[i as usize])).into_iter().flatten())
            .collect();
        if !span.reset(&triangles, intrinsics) {
            continue;
        }
        for triangle in &triangles {
            span.rasterise(triangle, intrinsics);
        }
        let Some(rect) = span.rect else { continue };
        for (i, (front, back)) in span.front.iter().zip(&span.back).enumerate() {
            if !front.is_finite() {
                continue;
            }
            let (row, col) = (rect.rows.0 + i / rect.width(), rect.cols.0 + i % rect.width());
            let reading = &mut depth[row * width + col];
            let metres = f64::from(*reading) * intrinsics.depth_scale;
            if *reading != 0 && metres >= f64::from(*front) - tolerance_m && metres <= f64::from(*back) + tolerance_m {
                *reading = 0;
                dropped += 1;
            }
        }
    }
    dropped
}

/// The nearest and farthest depth of one part per pixel over the pixels its image covers.
#[derive(Debug, Default)]
struct PartSpan {
    rect: Option<PixelRect>,
    front: Vec<f32>,
    back: Vec<f32>,
}

impl PartSpan {
    /// Sizes the span to the pixels the triangles can cover; false when none.
    fn reset(&mut self, triangles: &[[Point3<f64>; 3]], k: &CameraIntrinsics) -> bool {
        self.rect = PixelRect::covering(triangles.iter().flatten(), k);
        let Some(rect) = self.rect else { return false };
        self.front.clear();
        self.front.resize(rect.len(), f32::INFINITY);
        self.back.clear();
        self.back.resize(rect.len(), f32::NEG_INFINITY);
        true
    }

    /// Widens the span's depths by the triangle's.
    fn rasterise(&mut self, corners: &[Point3<f64>; 3], k: &CameraIntrinsics) {
        let Some(rect) = self.rect else { return };
        let (front, back) = (&mut self.front, &mut self.back);
        rasterise(corners, k, &rect, |col, row, z| {
            let cell = (row - rect.rows.0) * rect.width() + (col - rect.cols.0);
            front[cell] = front[cell].min(z as f32);
            back[cell] = back[cell].max(z as f32);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(half: f64) -> Vec<Point3<f64>> {
        let mut points = Vec::new();
        for x in [-half, half] {
            for y in [-half, half] {
                for z in [-half, half] {
                    points.push(Point3::new(x, y, z));
                }
            }
        }
        points
    }

    #[test]
    fn an_inflated_hull_moves_every_face_out_by_at_least_the_margin() {
        let hull = FilterMesh::inflated_hull(&cube(0.05), 0.01).unwrap();
        assert_eq!(hull.triangle_count(), 12);
        for v in &hull.vertices {
            // A cube's corner moves along its diagonal until each face is 1 cm further out.
            for axis in 0..3 {
                assert!((v[axis].abs() - 0.06).abs() < 1e-9, "{v}");
            }
        }
        assert!(FilterMesh::inflated_hull(&cube(0.05), -0.01).is_err());
        assert!(FilterMesh::inflated_hull(&[Point3::origin(); 3], 0.01).is_err());
    }

    /// Points on a sphere of `radius`, a Fibonacci lattice of `n`.
    fn sphere(radius: f64, n: usize) -> Vec<Point3<f64>> {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let (r, a) = ((1.0 - z * z).sqrt(), golden * i as f64);
                Point3::new(r * a.cos(), r * a.sin(), z) * radius
            })
            .collect()
    }

    #[test]
    fn a_smooth_part_gets_a_simpler_hull_that_still_holds_every_point_by_the_margin() {
        let (points, margin) = (sphere(0.05, 3000), 0.006);
        let (_, full) = convex_hull(&points).unwrap();
        let hull = FilterMesh::inflated_hull(&points, margin).unwrap();
        assert!(hull.triangle_count() * 4 < full.len(), "{} of {} triangles", hull.triangle_count(), full.len());
        for t in &hull.triangles {
            let [a, b, c] = t.map(|i| hull.vertices[i as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            let outside = points.iter().map(|p| n.dot(&(p - a))).fold(f64::NEG_INFINITY, f64::max);
            assert!(outside <= -margin + 1e-9, "a point {outside} m from a face, inside by less than the margin");
        }
        // Not much fatter than asked: the margin, the simplification's 1 mm and the cap's slack.
        assert!(hull.vertices.iter().all(|v| v.coords.norm() < 0.05 + margin + 0.003));
    }

    #[test]
    fn readings_inside_a_rendered_cube_go_and_readings_in_front_of_it_beyond_it_or_beside_it_stay() {
        let k = CameraIntrinsics { width: 64, height: 48, fx: 50.0, fy: 50.0, cx: 32.0, cy: 24.0, depth_scale: 0.001 };
        let mesh = Arc::new(FilterMesh::inflated_hull(&cube(0.1), 0.0).unwrap());
        let parts = [PlacedFilterMesh { mesh, pose: Pose::translation(0.0, 0.0, 1.0) }];
        // The cube spans z 0.9..1.1; its front face ±0.1/0.9·50 ≈ ±5.6 px around the centre.
        let centre = 24 * 64 + 32;
        let cases = [
            (centre, 900, true),       // on the front face
            (centre, 1100, true),      // on the back face (inside the part)
            (centre, 880, false),      // 2 cm in front: the held object before a finger
            (centre, 1150, false),     // 4.6 cm beyond the back face
            (centre + 5, 903, true),   // 5 px right: still on the face
            (centre + 6, 1000, false), // 6 px right: beside the cube
            (0, 1000, false),
        ];
        for (pixel, reading, dropped) in cases {
            let mut depth = vec![0u16; 64 * 48];
            depth[pixel] = reading;
            let count = remove_robot_pixels(&mut depth, &parts, &Pose::identity(), &k, 0.004);
            assert_eq!((count, depth[pixel] == 0), (usize::from(dropped), dropped), "pixel {pixel}, reading {reading}");
        }
    }
}
