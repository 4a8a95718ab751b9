//! Perception: depth frames to an object model fused by ICP, and the grasp estimate.

mod frame;
mod icp;
mod voxel_index;

pub use frame::{CameraIntrinsics, DepthFrame};
pub use icp::{register, IcpConfig, IcpResult, IcpStatus, IcpTarget, IcpTargetConfig};
pub use voxel_index::VoxelIndex;
