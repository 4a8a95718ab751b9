//! The robot's removal from a depth image as the paper's section V does it with
//! `realtime_urdf_filter` (its ref. [23]): the robot model is rendered at the joint state reported
//! with the frame into a depth buffer from the camera's (calibrated) pose, and every reading at or
//! within a depth tolerance of the rendered robot is dropped. Each part is rendered with its front
//! and back faces, so "of the robot" means inside a part along the pixel's ray (± the tolerance):
//! a reading in front of a part (the held object between the camera and a finger) stays, and so
//! does one beyond it, seen past the real part's edge where the inflated model covers the pixel.
//!
//! The model is never the simulator's geometry: each part is the convex hull of its mesh with
//! every face pushed out by at least a margin ([`FilterMesh::inflated_hull`]). The depths are
//! found by rasterising the hulls' triangles (perspective-correct, clipped at a near plane), not
//! by casting rays: per part, its front faces into a z-buffer of where each pixel's ray enters
//! it, then its back faces, each dropping the readings between that entry and its own exit
//! (`benches/perception.rs` times a whole frame).

use super::filter_mesh::FilterMesh;
use super::frame::CameraIntrinsics;
use super::raster::{clip_near, rasterise_rows, PixelRect};
use crate::geometry::Pose;
use nalgebra::Point3;
use std::sync::Arc;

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
/// beyond it (seen past the real part's edge where the inflated hull covers the pixel), and so do
/// the readings where the near plane cut a part's front faces away (a part within 2 cm of the
/// lens). Returns how many readings were dropped.
pub fn remove_robot_pixels(
    depth: &mut [u16],
    parts: &[PlacedFilterMesh],
    camera_in_world: &Pose,
    intrinsics: &CameraIntrinsics,
    tolerance_m: f64,
) -> usize {
    let world_in_camera = camera_in_world.inverse();
    let mut dropped = 0;
    let (mut entries, mut fronts, mut backs) = (Entries::default(), Vec::new(), Vec::new());
    for part in parts {
        let to_camera = world_in_camera * part.pose;
        let corners: Vec<Point3<f64>> = part.mesh.vertices.iter().map(|v| to_camera * v).collect();
        fronts.clear();
        backs.clear();
        for t in &part.mesh.triangles {
            let [a, b, c] = t.map(|i| corners[i as usize]);
            // The hull's faces wind outwards: a face whose normal points back at the camera (at
            // the origin) is where a pixel's ray enters the part, any other where it leaves.
            let faces = if (b - a).cross(&(c - a)).dot(&a.coords) < 0.0 { &mut fronts } else { &mut backs };
            faces.extend(clip_near(&[a, b, c]).into_iter().flatten());
        }
        if entries.render(&fronts, intrinsics) {
            dropped += backs.iter().map(|back| entries.drop_inside(back, intrinsics, depth, tolerance_m)).sum::<usize>();
        }
    }
    dropped
}

/// Where the rays of the pixels a part's front faces cover enter it, as 1/z (the nearest entry:
/// the largest; 0 where no front face covers the pixel).
#[derive(Debug, Default)]
struct Entries {
    rect: Option<PixelRect>,
    inverse_depth: Vec<f32>,
}

impl Entries {
    /// Renders the front faces; false when they cover no pixel.
    fn render(&mut self, fronts: &[[Point3<f64>; 3]], k: &CameraIntrinsics) -> bool {
        self.rect = PixelRect::covering(fronts.iter().flatten(), k);
        let Some(rect) = self.rect else { return false };
        self.inverse_depth.clear();
        self.inverse_depth.resize(rect.len(), 0.0);
        for front in fronts {
            rasterise_rows(front, k, &rect, |span| {
                let cells = &mut self.inverse_depth[rect.cells(&span)];
                for (cell, w) in cells.iter_mut().zip(span.inverse_depths()) {
                    let w = w as f32;
                    if w > *cell {
                        *cell = w;
                    }
                }
            });
        }
        true
    }

    /// Drops (sets to 0) the readings of `depth` that the back face covers between the part's
    /// entry and its exit there, both widened by `tolerance_m`: z ≥ z_entry − tolerance and
    /// z ≤ z_exit + tolerance, tested as products with w = 1/z. Where two back faces cover a pixel
    /// (the part's hull is convex only up to its inflation), the farther one decides. Returns how
    /// many it dropped.
    fn drop_inside(&self, back: &[Point3<f64>; 3], k: &CameraIntrinsics, depth: &mut [u16], tolerance_m: f64) -> usize {
        let Some(rect) = self.rect else { return 0 };
        let (image, mut dropped) = (PixelRect::image(k), 0);
        rasterise_rows(back, k, &rect, |span| {
            let entries = &self.inverse_depth[rect.cells(&span)];
            let readings = &mut depth[image.cells(&span)];
            for ((reading, entry), exit) in readings.iter_mut().zip(entries).zip(span.inverse_depths()) {
                let metres = f64::from(*reading) * k.depth_scale;
                if *reading != 0 && (metres + tolerance_m) * f64::from(*entry) >= 1.0 && (metres - tolerance_m) * exit <= 1.0 {
                    *reading = 0;
                    dropped += 1;
                }
            }
        });
        dropped
    }
}

#[cfg(test)]
mod tests {
    use super::super::filter_mesh::tests::cube;
    use super::*;

    #[test]
    fn readings_inside_a_rendered_cube_go_and_readings_in_front_of_it_beyond_it_or_beside_it_stay() {
        let k = CameraIntrinsics { width: 64, height: 48, fx: 50.0, fy: 50.0, cx: 32.0, cy: 24.0, depth_scale: 0.001 };
        let mesh = Arc::new(FilterMesh::inflated_hull(&cube(0.1), 0.0, 0.0).unwrap());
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
