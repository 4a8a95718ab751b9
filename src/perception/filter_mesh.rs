//! The robot model the URDF filter renders ([`super::remove_robot_pixels`]): each part a convex
//! hull of its link mesh, simplified to a few hundred triangles and inflated by a margin, as real
//! filters inflate their link shapes to absorb calibration error, joint-state lag and mixed pixels
//! at the silhouette. Never the simulator's geometry.

use crate::{Error, Result};
use nalgebra::{Point3, Vector3};

/// A convex, inflated stand-in for one robot part, in its link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterMesh {
    pub(super) vertices: Vec<Point3<f64>>,
    /// Wound outwards: (b − a) × (c − a) points out of the part.
    pub(super) triangles: Vec<[u32; 3]>,
}

impl FilterMesh {
    /// The convex hull of `points` (parry's), simplified until the original stands beyond none of
    /// its faces by more than `tolerance_m` ([`simplified`]), with every vertex moved out
    /// ([`inflated`]) far enough that each face's plane moves out by at least the margin and what
    /// the original hull stands beyond the simplified one, so that it still holds the original by
    /// the margin. Errors: fewer than four points not in one plane, a negative or non-finite
    /// margin or tolerance.
    pub fn inflated_hull(points: &[Point3<f64>], margin_m: f64, tolerance_m: f64) -> Result<Self> {
        if !(margin_m.is_finite() && margin_m >= 0.0) {
            return Err(Error::InvalidConfig(format!("the robot filter's margin ([perception] robot_margin_m) must be ≥ 0 m, got {margin_m}")));
        }
        if !(tolerance_m.is_finite() && tolerance_m >= 0.0) {
            return Err(Error::InvalidConfig(format!("a filter hull's simplification tolerance must be ≥ 0 m, got {tolerance_m}")));
        }
        let (original, triangles) = convex_hull(points)?;
        let (vertices, triangles, excess) = simplified(&original, triangles, tolerance_m)?;
        let vertices = inflated(&vertices, &triangles, margin_m + excess);
        Ok(Self { vertices, triangles })
    }

    /// The hull's triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }
}

/// parry's convex hull of `points`, refused with fewer than four faces.
fn convex_hull(points: &[Point3<f64>]) -> Result<(Vec<Point3<f64>>, Vec<[u32; 3]>)> {
    let (vertices, triangles) = parry3d_f64::transformation::try_convex_hull(points)
        .map_err(|e| Error::InvalidCloud(format!("a robot part has no convex hull: {e:?}")))?;
    if triangles.len() < 4 {
        return Err(Error::InvalidCloud(format!("a robot part's hull has {} faces; a solid needs 4", triangles.len())));
    }
    Ok((vertices, triangles))
}

/// The unit normal of a triangle wound outwards, `None` when it has no area.
fn face_normal(vertices: &[Point3<f64>], t: &[u32; 3]) -> Option<Vector3<f64>> {
    let [a, b, c] = t.map(|i| vertices[i as usize]);
    (b - a).cross(&(c - a)).try_normalize(1e-15)
}

/// Per face: how far the farthest of `points` stands beyond its plane (0 when none does), and
/// which point that is.
fn farthest_beyond(vertices: &[Point3<f64>], triangles: &[[u32; 3]], points: &[Point3<f64>]) -> Vec<(f64, usize)> {
    let beyond = |(i, p): (usize, &Point3<f64>), n: &Vector3<f64>, a: &Point3<f64>| (n.dot(&(p - a)), i);
    triangles
        .iter()
        .map(|t| {
            face_normal(vertices, t).map_or((0.0, 0), |n| {
                let a = vertices[t[0] as usize];
                points.iter().enumerate().map(|p| beyond(p, &n, &a)).fold((0.0, 0), |m, e| if e.0 > m.0 { e } else { m })
            })
        })
        .collect()
}

/// A link mesh's hull keeps every vertex of its smooth surface (thousands of triangles, each a
/// rasterisation set-up per frame for a pixel or two). The simplified hull grows from the hull of
/// the extreme vertices along the axes as Quickhull grows a hull, each round adding, for every
/// face that the original's vertices stand beyond by more than `tolerance_m`, the
/// vertex farthest beyond it, until none does. The answer's last value is the largest such excess
/// (with its planes pushed out by that, the simplified hull contains the original). The original
/// hull when the extreme vertices span no solid.
fn simplified(original: &[Point3<f64>], triangles: Vec<[u32; 3]>, tolerance_m: f64) -> Result<(Vec<Point3<f64>>, Vec<[u32; 3]>, f64)> {
    let along = |axis: usize| move |a: &usize, b: &usize| original[*a][axis].total_cmp(&original[*b][axis]);
    let mut kept: Vec<usize> = (0..3).flat_map(|axis| [(0..original.len()).min_by(along(axis)), (0..original.len()).max_by(along(axis))]).flatten().collect();
    loop {
        kept.sort_unstable();
        kept.dedup();
        let points: Vec<Point3<f64>> = kept.iter().map(|&i| original[i]).collect();
        let Ok((fewer, faces)) = convex_hull(&points) else {
            return Ok((original.to_vec(), triangles, 0.0));
        };
        let beyond = farthest_beyond(&fewer, &faces, original);
        let before = kept.len();
        kept.extend(beyond.iter().filter(|(excess, _)| *excess > tolerance_m).map(|(_, i)| *i));
        kept.sort_unstable();
        kept.dedup();
        if kept.len() == before {
            return Ok((fewer, faces, beyond.into_iter().map(|(excess, _)| excess).fold(0.0, f64::max)));
        }
    }
}

/// The hull's vertices moved out so that each face's plane moves out by at least `margin_m`: each
/// vertex along its angle-weighted pseudo-normal (independent of how the hull's faces are cut into
/// triangles), over the least cosine between that direction and the normals of its faces (at a
/// vertex sharper than about 78° from a face the cosine counts as 0.2, capping the move at five
/// margins).
fn inflated(vertices: &[Point3<f64>], triangles: &[[u32; 3]], margin_m: f64) -> Vec<Point3<f64>> {
    let normals: Vec<Option<Vector3<f64>>> = triangles.iter().map(|t| face_normal(vertices, t)).collect();
    let mut sums = vec![Vector3::zeros(); vertices.len()];
    for (t, n) in triangles.iter().zip(&normals) {
        let Some(n) = n else { continue };
        for corner in 0..3 {
            let [a, b, c] = [0, 1, 2].map(|k| vertices[t[(corner + k) % 3] as usize]);
            sums[t[corner] as usize] += n * (b - a).angle(&(c - a));
        }
    }
    let directions: Vec<Vector3<f64>> = sums.iter().map(|s| s.try_normalize(1e-12).unwrap_or_else(Vector3::zeros)).collect();
    let mut worst_cos = vec![1.0f64; vertices.len()];
    for (t, n) in triangles.iter().zip(&normals) {
        for &i in t {
            let cos = n.map_or(1.0, |n| n.dot(&directions[i as usize]));
            worst_cos[i as usize] = worst_cos[i as usize].min(cos);
        }
    }
    vertices.iter().zip(directions.iter().zip(&worst_cos)).map(|(v, (d, cos))| v + d * (margin_m / cos.max(0.2))).collect()
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    pub(crate) fn cube(half: f64) -> Vec<Point3<f64>> {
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
        let hull = FilterMesh::inflated_hull(&cube(0.05), 0.01, 0.0).unwrap();
        assert_eq!(hull.triangle_count(), 12);
        for v in &hull.vertices {
            // A cube's corner moves along its diagonal until each face is 1 cm further out.
            for axis in 0..3 {
                assert!((v[axis].abs() - 0.06).abs() < 1e-9, "{v}");
            }
        }
        assert!(FilterMesh::inflated_hull(&cube(0.05), -0.01, 0.0).is_err());
        assert!(FilterMesh::inflated_hull(&cube(0.05), 0.01, f64::NAN).is_err());
        assert!(FilterMesh::inflated_hull(&[Point3::origin(); 3], 0.01, 0.0).is_err());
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
    fn a_smooth_part_gets_a_simpler_hull_the_looser_the_tolerance_that_still_holds_every_point_by_the_margin() {
        let (points, margin) = (sphere(0.05, 3000), 0.006);
        let (_, full) = convex_hull(&points).unwrap();
        let mut triangles = Vec::new();
        for tolerance in [0.0002, 0.002] {
            let hull = FilterMesh::inflated_hull(&points, margin, tolerance).unwrap();
            triangles.push(hull.triangle_count());
            for t in &hull.triangles {
                let [a, b, c] = t.map(|i| hull.vertices[i as usize]);
                let n = (b - a).cross(&(c - a)).normalize();
                let outside = points.iter().map(|p| n.dot(&(p - a))).fold(f64::NEG_INFINITY, f64::max);
                assert!(outside <= -margin + 1e-9, "a point {outside} m from a face, inside by less than the margin");
            }
            // Not much fatter than asked: the margin, the tolerance and the corners' slack.
            assert!(hull.vertices.iter().all(|v| v.coords.norm() < 0.05 + margin + tolerance + 0.002), "tolerance {tolerance}");
        }
        assert!(triangles[1] * 4 < triangles[0] && triangles[0] < full.len(), "{triangles:?} of {} triangles", full.len());
    }
}
