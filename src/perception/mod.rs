//! Perception: depth frames to an object model fused by ICP, and the grasp estimate.

mod camera;
mod depth_filter;
mod depth_io;
mod frame;
mod fusion;
mod grasp;
mod icp;
mod segment;
mod view_normals;
mod voxel_index;

pub use camera::{parse_camera_json, read_camera_json, CameraConfig};
pub use depth_filter::{back_project, depth_view_cloud, filter_depth, BilateralFilter, DepthFilter, Smoothing};
pub use depth_io::{read_depth_frame, read_depth_png, read_mask_png, write_depth_png, RawImage};
pub use frame::{CameraIntrinsics, DepthFrame};
pub use fusion::{FusedModel, FusionConfig, FusionReport};
pub use grasp::{estimate_grasp, planar_grasp, GraspEstimate};
pub use icp::{register, IcpConfig, IcpResult, IcpStatus, IcpTarget, IcpTargetConfig};
pub use segment::{crop, fit_plane, remove_plane, remove_robot, segment_object, CropRegion, Plane, PlaneFit, RobotBody, Segmentation};
pub use view_normals::estimate_view_normals;
pub use voxel_index::{IndexedPoint, VoxelIndex};
