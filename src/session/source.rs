//! Where the loop's depth frames come from: the simulated camera, a recording, or a folder of
//! depth PNGs. The loop only sees [`DepthSource`].

use crate::geometry::Pose;
use nalgebra::Point3;
use crate::perception::{read_camera_json, read_depth_frame, DepthFrame};
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// A camera, real or not: one frame per call, taken now (the arms are still when the loop looks).
pub trait DepthSource {
    /// The next frame at session time `time`, or `None` when the source has no more frames.
    fn capture(&mut self, time: f64) -> Result<Option<DepthFrame>>;
}

/// What a simulator knows and a lab does not: the object's true pose in the fingertip frame,
/// and what each pixel of the last frame showed.
pub trait GroundTruth {
    /// The true `object_in_fingertip`.
    fn object_in_fingertip(&self) -> Pose;

    /// How many of `points` (world frame, back-projected from the last captured `frame` at the
    /// camera pose `camera_in_world`, the one perception placed them with) were read from pixels
    /// that showed the robot; `None` when unknown.
    fn robot_points(&self, _points: &[Point3<f64>], _frame: &DepthFrame, _camera_in_world: &Pose) -> Option<usize> {
        None
    }
}

/// A folder of 16-bit depth PNGs (read in file-name order) with the camera JSON that describes
/// them (`camera.json` in the folder, with `camera_in_world`).
#[derive(Debug)]
pub struct DepthFolder {
    frames: Vec<PathBuf>,
    next: usize,
    intrinsics: crate::perception::CameraIntrinsics,
    camera_in_world: Pose,
}

impl DepthFolder {
    /// The PNGs of `folder`, described by `folder/camera.json`.
    pub fn open(folder: &Path) -> Result<Self> {
        let camera_path = folder.join("camera.json");
        let camera = read_camera_json(&camera_path)?;
        let camera_in_world = camera
            .camera_in_world
            .ok_or_else(|| Error::file(&camera_path, "the camera JSON needs `camera_in_world` for a session"))?;
        let mut frames: Vec<PathBuf> = std::fs::read_dir(folder)
            .map_err(|e| Error::io(folder, e))?
            .filter_map(|entry| entry.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")))
            .collect();
        frames.sort();
        if frames.is_empty() {
            return Err(Error::file(folder, "no depth PNG in the folder"));
        }
        Ok(Self { frames, next: 0, intrinsics: camera.intrinsics, camera_in_world })
    }
}

impl DepthSource for DepthFolder {
    fn capture(&mut self, time: f64) -> Result<Option<DepthFrame>> {
        let Some(path) = self.frames.get(self.next) else { return Ok(None) };
        self.next += 1;
        read_depth_frame(path, self.intrinsics, self.camera_in_world, time).map(Some)
    }
}
