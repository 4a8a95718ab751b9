//! A depth frame: 16-bit depth image, pinhole intrinsics, camera pose and timestamp — the one type
//! the simulated camera renders, files and recordings hold, and perception reads.

use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// Pinhole camera intrinsics of a depth image.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraIntrinsics {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Focal lengths, pixels.
    pub fx: f64,
    /// Focal lengths, pixels.
    pub fy: f64,
    /// Principal point, pixels.
    pub cx: f64,
    /// Principal point, pixels.
    pub cy: f64,
    /// Metres per depth unit (0.001 for millimetres).
    pub depth_scale: f64,
}

impl CameraIntrinsics {
    /// Where the camera-frame point `p` (in front of the camera) falls in the image: column and
    /// row in pixels, pixel centres at integers (as [`super::back_project`] reads them).
    pub fn project(&self, p: &Point3<f64>) -> [f64; 2] {
        [self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy]
    }

    /// The Kinect v2 depth camera of the paper's experiments: 512×424, f ≈ 365 px, millimetres.
    pub fn kinect_v2() -> Self {
        Self { width: 512, height: 424, fx: 365.0, fy: 365.0, cx: 256.0, cy: 212.0, depth_scale: 0.001 }
    }

    /// Checks that the intrinsics describe a usable camera.
    pub fn validate(&self) -> Result<()> {
        let positive = [self.fx, self.fy, self.depth_scale];
        if self.width == 0 || self.height == 0 || positive.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::InvalidConfig(format!("unusable camera intrinsics {self:?}")));
        }
        if !(self.cx.is_finite() && self.cy.is_finite()) {
            return Err(Error::InvalidConfig("principal point is not finite".into()));
        }
        Ok(())
    }
}

/// One depth image with everything needed to turn it into points in the robot's base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthFrame {
    /// Row-major depth, `intrinsics.width × intrinsics.height` values, 0 = no reading.
    pub depth: Vec<u16>,
    /// The camera model.
    pub intrinsics: CameraIntrinsics,
    /// The camera's optical frame (x right, y down, z forward) in the robot base (world) frame.
    pub camera_in_world: Pose,
    /// Seconds since the session started.
    pub timestamp: f64,
}

impl DepthFrame {
    /// A frame, checked for a depth buffer of the right size.
    pub fn new(depth: Vec<u16>, intrinsics: CameraIntrinsics, camera_in_world: Pose, timestamp: f64) -> Result<Self> {
        intrinsics.validate()?;
        let expected = intrinsics.width as usize * intrinsics.height as usize;
        if depth.len() != expected {
            return Err(Error::InvalidConfig(format!(
                "depth buffer has {} values, the {}x{} camera needs {expected}",
                depth.len(),
                intrinsics.width,
                intrinsics.height
            )));
        }
        Ok(Self { depth, intrinsics, camera_in_world, timestamp })
    }

    /// The depth at pixel (u, v) in metres, `None` for no reading or outside the image.
    pub fn depth_m(&self, u: u32, v: u32) -> Option<f64> {
        if u >= self.intrinsics.width || v >= self.intrinsics.height {
            return None;
        }
        let raw = self.depth[(v * self.intrinsics.width + u) as usize];
        (raw != 0).then_some(raw as f64 * self.intrinsics.depth_scale)
    }
}
