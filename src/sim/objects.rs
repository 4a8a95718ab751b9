//! Object models: a mesh loaded from a file, or one of the paper's objects built from primitives
//! (the hammer of Fig. 6, the glue bottle of Fig. 8, the plug box of Fig. 10, the spatula of
//! Fig. 12), each resting on the table with its object frame at the centre of its bounding box,
//! z up, x along its length. Touching primitives overlap by a few millimetres so that the faces
//! they share lie strictly inside the union and are not sampled.

use crate::cloud::{sample_surface, MeshSampling, PointCloud};
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{Cuboid, Cylinder, TriMesh};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// The paper's four objects, built procedurally.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProceduralShape {
    /// A cylindrical handle along x with a taller box head at +x (Fig. 6).
    Hammer,
    /// A cylindrical body (44 mm: the YuMi gripper opens to 50 mm) lying along x with a narrower
    /// neck and cap at +x (Fig. 8).
    GlueBottle,
    /// A flat box (Fig. 10).
    PlugBox,
    /// A flat handle along x with a wider, thinner blade at +x (Fig. 12).
    Spatula,
}

/// One convex primitive of a procedural object, placed in the object frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Part {
    /// A box with these half extents.
    Box { pose: Pose, half_extents: Vector3<f64> },
    /// A cylinder along the pose's y axis.
    Cylinder { pose: Pose, half_height: f64, radius: f64 },
}

/// Subdivisions of a cylinder's circumference when meshed.
const CYLINDER_SEGMENTS: u32 = 48;

impl Part {
    fn pose(&self) -> &Pose {
        match self {
            Part::Box { pose, .. } | Part::Cylinder { pose, .. } => pose,
        }
    }

    fn mesh_buffers(&self) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        let (vertices, indices) = match self {
            Part::Box { half_extents, .. } => Cuboid::new(*half_extents).to_trimesh(),
            Part::Cylinder { half_height, radius, .. } => {
                Cylinder::new(*half_height, *radius).to_trimesh(CYLINDER_SEGMENTS)
            }
        };
        (vertices.into_iter().map(|v| self.pose() * v).collect(), indices)
    }

    /// Whether `point` is strictly inside this primitive (by more than `margin`).
    fn contains_strictly(&self, point: &Point3<f64>, margin: f64) -> bool {
        let projection = match self {
            Part::Box { pose, half_extents } => Cuboid::new(*half_extents).project_point(pose, point, false),
            Part::Cylinder { pose, half_height, radius } => {
                Cylinder::new(*half_height, *radius).project_point(pose, point, false)
            }
        };
        projection.is_inside && (projection.point - point).norm() > margin
    }
}

/// An object the simulator and the planner can use: its triangle mesh and, for procedural
/// objects, the primitives it is the union of.
#[derive(Debug, Clone)]
pub struct ObjectModel {
    mesh: TriMesh,
    parts: Vec<Part>,
}

fn along_x(center: [f64; 3]) -> Pose {
    Pose::from_parts(
        Translation3::new(center[0], center[1], center[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -FRAC_PI_2),
    )
}

fn at(center: [f64; 3]) -> Pose {
    Pose::translation(center[0], center[1], center[2])
}

impl ProceduralShape {
    /// The primitives, before centring on the bounding box.
    fn parts(&self) -> Vec<Part> {
        match self {
            ProceduralShape::Hammer => vec![
                Part::Cylinder { pose: along_x([-0.015, 0.0, 0.0]), half_height: 0.135, radius: 0.015 },
                Part::Box { pose: at([0.13, 0.0, 0.0]), half_extents: Vector3::new(0.02, 0.06, 0.025) },
            ],
            ProceduralShape::GlueBottle => vec![
                Part::Cylinder { pose: along_x([0.0, 0.0, 0.0]), half_height: 0.06, radius: 0.022 },
                Part::Cylinder { pose: along_x([0.0725, 0.0, 0.0]), half_height: 0.0175, radius: 0.014 },
                Part::Cylinder { pose: along_x([0.0975, 0.0, 0.0]), half_height: 0.0125, radius: 0.009 },
            ],
            ProceduralShape::PlugBox => {
                vec![Part::Box { pose: at([0.0, 0.0, 0.0]), half_extents: Vector3::new(0.06, 0.04, 0.0125) }]
            }
            ProceduralShape::Spatula => vec![
                Part::Box { pose: at([-0.0475, 0.0, 0.0]), half_extents: Vector3::new(0.1025, 0.01, 0.004) },
                Part::Box { pose: at([0.09, 0.0, -0.0025]), half_extents: Vector3::new(0.04, 0.03, 0.0015) },
            ],
        }
    }
}

impl ObjectModel {
    /// A procedural object, centred on its bounding box.
    pub fn procedural(shape: ProceduralShape) -> Self {
        let parts = shape.parts();
        let mesh = union_mesh(&parts);
        let aabb = mesh.local_aabb();
        let shift = Pose::translation(-aabb.center().x, -aabb.center().y, -aabb.center().z);
        let parts: Vec<Part> = parts
            .into_iter()
            .map(|p| match p {
                Part::Box { pose, half_extents } => Part::Box { pose: shift * pose, half_extents },
                Part::Cylinder { pose, half_height, radius } => {
                    Part::Cylinder { pose: shift * pose, half_height, radius }
                }
            })
            .collect();
        Self { mesh: union_mesh(&parts), parts }
    }

    /// A mesh object (its own frame, as in the file).
    pub fn from_mesh(mesh: TriMesh) -> Self {
        Self { mesh, parts: Vec::new() }
    }

    /// The triangle mesh (for procedural objects, the primitives' meshes together).
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// The object's surface sampled into a cloud with outward normals. For procedural objects
    /// samples that fall inside another primitive are dropped, so only the outer surface remains.
    pub fn surface_cloud(&self, sampling: &MeshSampling) -> Result<PointCloud> {
        if self.parts.is_empty() {
            return sample_surface(&self.mesh, sampling);
        }
        let total: f64 = self.parts.iter().map(part_area).sum();
        let mut points = Vec::new();
        let mut normals = Vec::new();
        let mut rng = ChaCha8Rng::seed_from_u64(sampling.seed);
        for (i, part) in self.parts.iter().enumerate() {
            let (vertices, indices) = part.mesh_buffers();
            let part_mesh = TriMesh::new(vertices, indices)
                .map_err(|e| Error::InvalidCloud(format!("procedural part {i}: {e:?}")))?;
            let share = part_area(part) / total;
            let max_points = ((sampling.max_points as f64 * share) as usize).max(1);
            let sub = MeshSampling { max_points, seed: rng.random(), ..*sampling };
            let cloud = sample_surface(&part_mesh, &sub)?;
            let normals_in = cloud.normals().unwrap_or_default();
            for (k, p) in cloud.points().iter().enumerate() {
                let normal = normals_in.get(k).copied().unwrap_or(Vector3::z());
                // Hidden: inside another primitive, or on a face it covers (a handle's end cap
                // flush with the head's face), where stepping out along the normal enters it.
                let stepped_out = p + normal * 1e-6;
                let hidden = self.parts.iter().enumerate().any(|(j, other)| {
                    j != i && (other.contains_strictly(p, 1e-6) || other.contains_strictly(&stepped_out, 0.0))
                });
                if !hidden {
                    points.push(*p);
                    normals.push(normal);
                }
            }
        }
        PointCloud::new(points, Some(normals))
    }
}

fn part_area(part: &Part) -> f64 {
    match part {
        Part::Box { half_extents: h, .. } => 8.0 * (h.x * h.y + h.y * h.z + h.x * h.z),
        Part::Cylinder { half_height, radius, .. } => {
            2.0 * std::f64::consts::PI * radius * (2.0 * half_height + radius)
        }
    }
}

fn union_mesh(parts: &[Part]) -> TriMesh {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for part in parts {
        let (v, i) = part.mesh_buffers();
        let base = vertices.len() as u32;
        vertices.extend(v);
        indices.extend(i.into_iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }
    TriMesh::new(vertices, indices).expect("procedural primitives always mesh")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn procedural_clouds_have_outward_normals_and_no_interior_points() {
        let hammer = ObjectModel::procedural(ProceduralShape::Hammer);
        let cloud = hammer.surface_cloud(&MeshSampling::default()).unwrap();
        let aabb = hammer.mesh().local_aabb();
        assert!(aabb.center().coords.norm() < 1e-9);
        let normals = cloud.normals().unwrap();
        // Outward: moving a little along the normal leaves every primitive.
        for (p, n) in cloud.points().iter().zip(normals).step_by(97) {
            let outside = p + n * 1e-4;
            assert!(hammer.parts.iter().all(|part| !part.contains_strictly(&outside, 0.0)), "{p} {n}");
        }
        // The handle's surface inside the head was dropped.
        let head = &hammer.parts[1];
        assert!(cloud.points().iter().all(|p| !head.contains_strictly(p, 1e-6)));
    }
}
