//! The scenario's `[object]` table: where the object's shape comes from.

use crate::cloud::{load_mesh, read_ply, sample_surface, MeshSampling, PointCloud};
use crate::planner::Coverage;
use crate::sim::{ObjectModel, ProceduralShape};
use crate::{Error, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObjectTable {
    mesh: Option<PathBuf>,
    cloud: Option<PathBuf>,
    shape: Option<ProceduralShape>,
    depth: Option<PathBuf>,
    intrinsics: Option<PathBuf>,
    mask: Option<PathBuf>,
    #[serde(default = "unit_scale")]
    scale: f64,
    coverage: Option<Coverage>,
    sample_spacing: Option<f64>,
}

fn unit_scale() -> f64 {
    1.0
}

/// Where the object's shape comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectSource {
    /// An STL or OBJ mesh (sampled into a surface cloud for planning).
    Mesh(PathBuf),
    /// A PLY point cloud.
    Cloud(PathBuf),
    /// One of the paper's procedural objects.
    Procedural(ProceduralShape),
    /// A depth image (16-bit PNG) with its camera JSON and an optional object mask (non-zero
    /// pixels are the object): the object frame is the camera's optical frame (x right, y down,
    /// z forward, metres), as in the paper's own input.
    Depth {
        /// The depth PNG.
        depth: PathBuf,
        /// The camera JSON (intrinsics).
        intrinsics: PathBuf,
        /// The mask PNG.
        mask: Option<PathBuf>,
    },
}

/// The object of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSpec {
    /// Where its shape comes from (paths resolved).
    pub source: ObjectSource,
    /// Factor applied to file coordinates (0.001 for millimetres).
    pub scale: f64,
    /// Whether the cloud shows the whole object (meshes and shapes default to full, clouds to
    /// partial).
    pub coverage: Coverage,
    /// How densely meshes are sampled.
    pub sampling: MeshSampling,
}

impl ObjectSpec {
    pub(super) fn from_table(table: ObjectTable, base: &Path) -> Result<Self, String> {
        let resolve = |p: PathBuf| if p.is_absolute() { p } else { base.join(p) };
        let extras = table.intrinsics.is_some() || table.mask.is_some();
        let source = match (table.mesh, table.cloud, table.shape, table.depth) {
            (Some(mesh), None, None, None) => ObjectSource::Mesh(resolve(mesh)),
            (None, Some(cloud), None, None) => ObjectSource::Cloud(resolve(cloud)),
            (None, None, Some(shape), None) => ObjectSource::Procedural(shape),
            (None, None, None, Some(depth)) => ObjectSource::Depth {
                depth: resolve(depth),
                intrinsics: resolve(table.intrinsics.ok_or("[object] depth needs `intrinsics` (the camera JSON)")?),
                mask: table.mask.map(resolve),
            },
            _ => return Err("[object] needs exactly one of `mesh`, `cloud`, `shape` and `depth`".into()),
        };
        if !matches!(source, ObjectSource::Depth { .. }) && extras {
            return Err("[object] `intrinsics` and `mask` go with `depth`".into());
        }
        if !(table.scale.is_finite() && table.scale > 0.0) {
            return Err(format!("[object] scale = {} must be positive", table.scale));
        }
        let mut sampling = MeshSampling::default();
        if let Some(spacing) = table.sample_spacing {
            if !(spacing.is_finite() && spacing > 0.0) {
                return Err(format!("[object] sample_spacing = {spacing} must be positive"));
            }
            sampling.spacing = spacing;
        }
        let default_coverage = match source {
            ObjectSource::Cloud(_) | ObjectSource::Depth { .. } => Coverage::Partial,
            _ => Coverage::Full,
        };
        Ok(Self { source, scale: table.scale, coverage: table.coverage.unwrap_or(default_coverage), sampling })
    }

    /// The object's model for simulation, when it has a surface (meshes and shapes).
    pub fn model(&self) -> Result<Option<ObjectModel>> {
        Ok(match &self.source {
            ObjectSource::Mesh(path) => Some(ObjectModel::from_mesh(load_mesh(path, self.scale)?)),
            ObjectSource::Procedural(shape) => Some(ObjectModel::procedural(*shape)),
            ObjectSource::Cloud(_) | ObjectSource::Depth { .. } => None,
        })
    }

    /// The object's point cloud P for the planner, in the object frame.
    pub fn cloud(&self) -> Result<PointCloud> {
        match &self.source {
            ObjectSource::Cloud(path) => {
                let cloud = read_ply(path)?;
                if self.scale == 1.0 {
                    return Ok(cloud);
                }
                let points = cloud.points().iter().map(|p| p * self.scale).collect();
                PointCloud::new(points, cloud.normals().map(<[_]>::to_vec)).map_err(|e| Error::file(path, e.to_string()))
            }
            ObjectSource::Mesh(path) => sample_surface(&load_mesh(path, self.scale)?, &self.sampling)
                .map_err(|e| Error::file(path, e.to_string())),
            ObjectSource::Procedural(shape) => ObjectModel::procedural(*shape).surface_cloud(&self.sampling),
            ObjectSource::Depth { depth, intrinsics, mask } => depth_cloud(depth, intrinsics, mask.as_deref()),
        }
    }
}

/// The segmented partial view of a depth image in the camera's optical frame.
fn depth_cloud(depth: &Path, intrinsics: &Path, mask: Option<&Path>) -> Result<PointCloud> {
    use crate::perception::{depth_view_cloud, read_camera_json, read_depth_frame, read_mask_png, DepthFilter};
    let camera = read_camera_json(intrinsics)?;
    let frame = read_depth_frame(depth, camera.intrinsics, crate::geometry::Pose::identity(), 0.0)?;
    let mask = match mask {
        Some(path) => {
            let image = read_mask_png(path)?;
            if (image.width, image.height) != (camera.intrinsics.width, camera.intrinsics.height) {
                return Err(Error::file(path, "the mask's size differs from the depth image's"));
            }
            Some(image.data)
        }
        None => None,
    };
    depth_view_cloud(&frame, mask.as_deref(), &DepthFilter::default(), 0.006)
        .map_err(|e| Error::file(depth, format!("no usable object points: {e}")))
}
