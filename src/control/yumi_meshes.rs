//! The YuMi's coarse URDF meshes (`data/yumi/meshes/`), embedded in the binary so that an
//! installed `inhand` draws the robot without a data folder, and read into indexed triangle
//! meshes with vertex normals, as Rerun's `Mesh3D` takes them (f32, u32 indices).
//!
//! Each mesh is in its URDF link's frame (every visual and collision origin of `yumi.urdf` is the
//! identity), metres.

use crate::{Error, Result};
use nalgebra::Vector3;

/// One of the robot's meshes as shipped under `data/yumi/meshes/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct EmbeddedMesh {
    /// Its path under `data/yumi/meshes/` (for messages).
    pub source: &'static str,
    /// The file's bytes (binary STL).
    pub stl: &'static [u8],
}

macro_rules! embedded {
    ($path:literal) => {
        EmbeddedMesh { source: $path, stl: include_bytes!(concat!("../../data/yumi/meshes/", $path)) }
    };
}

/// `yumi_body` (the robot's base frame).
pub(crate) const BODY: EmbeddedMesh = embedded!("coarse/body.stl");
/// `yumi_link_1_*` .. `yumi_link_7_*`, the same for both arms, in chain order.
pub(crate) const LINKS: [EmbeddedMesh; 7] = [
    embedded!("coarse/link_1.stl"),
    embedded!("coarse/link_2.stl"),
    embedded!("coarse/link_3.stl"),
    embedded!("coarse/link_4.stl"),
    embedded!("coarse/link_5.stl"),
    embedded!("coarse/link_6.stl"),
    embedded!("coarse/link_7.stl"),
];
/// `gripper_*_base`.
pub(crate) const GRIPPER_BASE: EmbeddedMesh = embedded!("gripper/coarse/base.stl");
/// `gripper_*_finger_r` and `gripper_*_finger_l` (one mesh, the second finger turned by π).
pub(crate) const FINGER: EmbeddedMesh = embedded!("gripper/coarse/finger.stl");

/// An indexed triangle mesh in its link frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TriangleMesh {
    /// Vertex positions, metres.
    pub positions: Vec<[f32; 3]>,
    /// One unit normal per vertex: the area-weighted mean of its triangles' normals.
    pub normals: Vec<[f32; 3]>,
    /// Vertex indices of each triangle, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// Per-vertex normals: each triangle adds its (area-weighted) cross product to its corners. A
/// vertex of degenerate triangles only gets +z, so every normal is unit length.
fn vertex_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut sums = vec![Vector3::<f32>::zeros(); positions.len()];
    for triangle in triangles {
        let [a, b, c] = triangle.map(|i| Vector3::from(positions[i as usize]));
        let normal = (b - a).cross(&(c - a));
        for &i in triangle {
            sums[i as usize] += normal;
        }
    }
    sums.into_iter()
        .map(|sum| match sum.try_normalize(0.0) {
            Some(unit) if unit.iter().all(|c| c.is_finite()) => unit.into(),
            _ => [0.0, 0.0, 1.0],
        })
        .collect()
}

impl EmbeddedMesh {
    /// The mesh, indexed (coincident corners of the STL's triangles are one vertex). A failure is
    /// a damaged file in the build (the unit tests read every embedded mesh).
    pub(crate) fn read(&self) -> Result<TriangleMesh> {
        let source = || format!("data/yumi/meshes/{} (embedded)", self.source);
        let mesh = stl_io::read_stl(&mut std::io::Cursor::new(self.stl))
            .map_err(|e| Error::file(source(), format!("not a readable STL file: {e}")))?;
        let positions: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| v.0).collect();
        if positions.iter().flatten().any(|c| !c.is_finite()) {
            return Err(Error::file(source(), "a vertex is not finite"));
        }
        let triangles = mesh
            .faces
            .iter()
            .map(|face| {
                let index = |i: usize| u32::try_from(face.vertices[i]).ok().filter(|&v| (v as usize) < positions.len());
                match (index(0), index(1), index(2)) {
                    (Some(a), Some(b), Some(c)) => Ok([a, b, c]),
                    _ => Err(Error::file(source(), "a triangle refers to a vertex that does not exist")),
                }
            })
            .collect::<Result<Vec<_>>>()?;
        if triangles.is_empty() {
            return Err(Error::file(source(), "no triangles"));
        }
        let normals = vertex_normals(&positions, &triangles);
        Ok(TriangleMesh { positions, normals, triangles })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::DualArmModel;
    use crate::session::robot_bodies::{BASE_BOX, FINGER_BOX};

    /// Axis-aligned bounds of a mesh: (min, max).
    fn bounds(mesh: &TriangleMesh) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &mesh.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(f64::from(p[k]));
                hi[k] = hi[k].max(f64::from(p[k]));
            }
        }
        (lo, hi)
    }

    fn read(mesh: &EmbeddedMesh) -> TriangleMesh {
        mesh.read().unwrap_or_else(|e| panic!("{}: {e}", mesh.source))
    }

    fn assert_matches_box(mesh: &EmbeddedMesh, (centre, half): ([f64; 3], [f64; 3])) {
        let (lo, hi) = bounds(&read(mesh));
        for k in 0..3 {
            assert!((lo[k] - (centre[k] - half[k])).abs() < 1e-4, "{}: min {lo:?}, box {centre:?} ± {half:?}", mesh.source);
            assert!((hi[k] - (centre[k] + half[k])).abs() < 1e-4, "{}: max {hi:?}, box {centre:?} ± {half:?}", mesh.source);
        }
    }

    fn assert_contains(mesh: &EmbeddedMesh, point: [f64; 3]) {
        let (lo, hi) = bounds(&read(mesh));
        let margin = 2e-3;
        let inside = (0..3).all(|k| point[k] >= lo[k] - margin && point[k] <= hi[k] + margin);
        assert!(inside, "{}: {point:?} outside {lo:?}..{hi:?}", mesh.source);
    }

    #[test]
    fn every_embedded_mesh_reads_as_an_indexed_mesh_with_unit_normals() {
        for mesh in [BODY, GRIPPER_BASE, FINGER].iter().chain(LINKS.iter()) {
            let read = read(mesh);
            // A binary STL holds its triangle count at byte 80; each triangle is kept.
            let count = u32::from_le_bytes([mesh.stl[80], mesh.stl[81], mesh.stl[82], mesh.stl[83]]) as usize;
            assert_eq!(read.triangles.len(), count, "{}", mesh.source);
            // Indexed: the STL's corners (3 per triangle) share vertices.
            assert!(read.positions.len() < count, "{}: {} vertices", mesh.source, read.positions.len());
            assert_eq!(read.normals.len(), read.positions.len(), "{}", mesh.source);
            for n in &read.normals {
                assert!(((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-5, "{}: {n:?}", mesh.source);
            }
            let (lo, hi) = bounds(&read);
            assert!((0..3).all(|k| hi[k] - lo[k] > 0.01 && hi[k] - lo[k] < 0.6), "{}: {lo:?}..{hi:?}", mesh.source);
        }
    }

    #[test]
    fn the_gripper_meshes_have_the_bounds_of_the_self_filter_boxes() {
        assert_matches_box(&FINGER, FINGER_BOX);
        assert_matches_box(&GRIPPER_BASE, BASE_BOX);
    }

    #[test]
    fn each_link_mesh_reaches_the_joint_that_carries_the_next_link() {
        let model = DualArmModel::yumi();
        for arm in [&model.left, &model.right] {
            assert_contains(&BODY, arm.joints[0].origin.translation.vector.into());
            for (mesh, next) in LINKS.iter().zip(&arm.joints[1..]) {
                assert_contains(mesh, next.origin.translation.vector.into());
            }
        }
        assert_contains(&LINKS[6], model.gripper_in_flange.translation.vector.into());
    }

    #[test]
    fn vertex_normals_point_out_of_a_counter_clockwise_triangle() {
        let normals = vertex_normals(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [5.0, 5.0, 5.0]], &[[0, 1, 2]]);
        assert_eq!(normals, vec![[0.0, 0.0, 1.0]; 4]);
        let flipped = vertex_normals(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[[0, 2, 1]]);
        assert_eq!(flipped[0], [0.0, 0.0, -1.0]);
    }
}
