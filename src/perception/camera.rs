//! Camera files: intrinsics and, optionally, the camera's pose in the robot base frame, as JSON.
//!
//! ```json
//! {
//!   "width": 512, "height": 424,
//!   "fx": 365.0, "fy": 365.0, "cx": 256.0, "cy": 212.0,
//!   "depth_scale": 0.001,
//!   "camera_in_world": { "translation": [0.6, 0.0, 0.5], "rotation_xyzw": [1.0, 0.0, 0.0, 0.0] }
//! }
//! ```
//! Instead of `fx, fy, cx, cy`, ROS CameraInfo's row-major 3×3 matrix `"K"` (ROS 1) or `"k"`
//! (ROS 2) is accepted: `[fx, 0, cx, 0, fy, cy, 0, 0, 1]`. `depth_scale` is metres per depth unit
//! (default 0.001, millimetres); `depth_factor` (units per metre, the TUM convention, e.g. 5000)
//! may be given instead. `camera_in_world` maps the optical frame (x right, y down, z forward)
//! to the robot base frame; `rotation_xyzw` is a unit quaternion (normalised on reading).

use super::CameraIntrinsics;
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use serde::Deserialize;
use std::path::Path;

/// What a camera file holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraConfig {
    /// The pinhole model and depth units.
    pub intrinsics: CameraIntrinsics,
    /// The camera's optical frame in the robot base frame, when the file gives it.
    pub camera_in_world: Option<Pose>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseJson {
    translation: [f64; 3],
    rotation_xyzw: [f64; 4],
}

#[derive(Debug, Deserialize)]
struct CameraJson {
    width: u32,
    height: u32,
    fx: Option<f64>,
    fy: Option<f64>,
    cx: Option<f64>,
    cy: Option<f64>,
    #[serde(alias = "k", rename = "K")]
    k: Option<Vec<f64>>,
    depth_scale: Option<f64>,
    depth_factor: Option<f64>,
    camera_in_world: Option<PoseJson>,
}

/// Parses a camera description (see the module docs).
pub fn parse_camera_json(text: &str) -> Result<CameraConfig> {
    let json: CameraJson = serde_json::from_str(text).map_err(|e| Error::InvalidConfig(format!("camera JSON: {e}")))?;
    let (fx, fy, cx, cy) = match (json.fx, json.fy, json.cx, json.cy, &json.k) {
        (Some(fx), Some(fy), Some(cx), Some(cy), _) => (fx, fy, cx, cy),
        (_, _, _, _, Some(k)) if k.len() == 9 => (k[0], k[4], k[2], k[5]),
        (_, _, _, _, Some(k)) => {
            return Err(Error::InvalidConfig(format!("camera matrix K has {} values, expected 9", k.len())));
        }
        _ => return Err(Error::InvalidConfig("camera JSON needs fx, fy, cx, cy or a 9-element K".into())),
    };
    let depth_scale = match (json.depth_scale, json.depth_factor) {
        (Some(_), Some(_)) => {
            return Err(Error::InvalidConfig("give depth_scale or depth_factor, not both".into()));
        }
        (Some(scale), None) => scale,
        (None, Some(factor)) if factor.is_finite() && factor > 0.0 => 1.0 / factor,
        (None, Some(factor)) => return Err(Error::InvalidConfig(format!("depth_factor {factor} must be positive"))),
        (None, None) => 0.001,
    };
    let intrinsics = CameraIntrinsics { width: json.width, height: json.height, fx, fy, cx, cy, depth_scale };
    intrinsics.validate()?;
    let camera_in_world = json.camera_in_world.map(pose_from_json).transpose()?;
    Ok(CameraConfig { intrinsics, camera_in_world })
}

fn pose_from_json(pose: PoseJson) -> Result<Pose> {
    let [x, y, z, w] = pose.rotation_xyzw;
    let q = Quaternion::new(w, x, y, z);
    let finite = pose.translation.iter().chain(&pose.rotation_xyzw).all(|v| v.is_finite());
    if !finite || q.norm() < 1e-9 {
        return Err(Error::InvalidConfig("camera_in_world must be finite with a non-zero quaternion".into()));
    }
    let [tx, ty, tz] = pose.translation;
    Ok(Pose::from_parts(Translation3::new(tx, ty, tz), UnitQuaternion::from_quaternion(q)))
}

/// Reads a camera file (see the module docs).
pub fn read_camera_json(path: &Path) -> Result<CameraConfig> {
    crate::files::check_size(path, crate::files::MAX_TEXT_BYTES, "a camera description")?;
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_camera_json(&text).map_err(|e| Error::file(path, e.to_string()))
}
