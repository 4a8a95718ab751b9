//! Perception: depth frames to an object model, and the grasp estimate.

mod frame;

pub use frame::{CameraIntrinsics, DepthFrame};
