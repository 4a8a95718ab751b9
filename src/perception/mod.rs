//! Perception: depth frames to an object model fused by ICP, and the grasp estimate (the visual
//! feedback of sections IV-VI: after each push the loop measures where the object now sits in the
//! hand instead of trusting the planned motion).
//!
//! # A guide
//!
//! **1. Read a frame.** A [`DepthFrame`] is a 16-bit depth image, its [`CameraIntrinsics`] and the
//! camera's pose in the robot base frame. Files: [`read_depth_frame`] / [`write_depth_png`]
//! (16-bit PNG, raw units, 0 = no reading; OpenCV decodes, and an 8-bit, corrupt or truncated file
//! is an [`crate::Error::File`]), [`read_camera_json`] (fx/fy/cx/cy or ROS `K`/`k`, `depth_scale`
//! in metres per unit, default 0.001, or the TUM `depth_factor` in units per metre, and the
//! optional `camera_in_world` pose; format in the `camera` module docs), [`read_mask_png`].
//!
//! **2. Filter and back-project.** [`filter_depth`] applies a [`DepthFilter`]: range limits, OpenCV
//! `medianBlur` (16-bit, 3 or 5) or `bilateralFilter` (on metres, 32-bit float), and flying-pixel
//! removal at depth edges (OpenCV dilate/erode of the 3×3 neighbourhood). Holes are never filled.
//! [`back_project`] turns the readings into points in the optical frame (x right, y down, z
//! forward, metres). [`depth_view_cloud`] does both plus a mask and normals facing the camera: the
//! segmented partial view the planner can start from when the object is given as a depth image.
//!
//! **3. Segment.** The robot goes first, from the depth image, as the paper's
//! `realtime_urdf_filter` does it: [`remove_robot_pixels`] rasterises the robot model (each part's
//! [`FilterMesh::inflated_hull`]) at the reported joint state and drops the readings between a
//! part's front and back faces, within a tolerance. Then [`segment_object`] removes the
//! table (RANSAC + least-squares [`fit_plane`], seeded, optionally constrained to a known up
//! direction), crops to a [`CropRegion`] around the grasp and drops the clusters too small to be
//! the object ([`drop_small_clusters`]: specks of the table the Kinect's artefacts lifted off it).
//!
//! **4. Register.** Build an [`IcpTarget`] from the object model once per model update, then
//! [`register`] each frame's object cloud to it from the controller's expected motion, on the
//! freedoms an [`IcpMotion`] allows (a free rigid motion, or the grasp's slide and turn in its
//! sliding plane, which is how the loop registers). Matches whose normals face apart (a thin
//! blade's back face) are rejected. The [`IcpResult`] carries `target_from_source`, iterations,
//! inlier ratio, RMSE, a conditioning figure, the covariance of the estimate (the Gauss-Newton
//! Hessian's inverse times the residual variance, inflated for neighbouring pixels that share
//! their errors) and an [`IcpStatus`]: only `Converged` may be trusted; `Degenerate` (a plane, a
//! slide along a symmetry axis), `InsufficientOverlap` and `NotConverged` mean "re-observe".
//! Motions the geometry cannot observe keep the guess (truncated pseudo-inverse) instead of
//! drifting. When nothing near the expected pose fits (the object jumped in the hand),
//! [`relocalise`] scores a grid of planar motions with the same robust cost
//! ([`alignment_costs`]) and refines the best. A fit that puts even 1 % of the view where earlier
//! frames clearly saw through is refined by a direct search that counts those points as
//! unmatched ([`fit_to_free_space`]): a partial model's fit can slide along a face it barely
//! feels.
//! Nearest neighbours come from [`VoxelIndex`], a dense cell-ordered grid: on the peer scene it
//! answers the bounded queries about 10× faster than the hashed [`crate::cloud::SpatialGrid`].
//!
//! **5. Fuse.** [`FusedModel`] averages registered views into voxels in the object frame (points,
//! normals, counts) with a hard bound on voxels: a full model refuses new voxels and says so in
//! the [`FusionReport`], so what was hidden at the start becomes known after pushes (section VI).
//!
//! **6. Know what was seen.** [`DepthViewSpace`] keeps each trusted frame's filtered depth with the
//! camera's pose in the object frame and answers, for the planner's [`crate::planner::ObservedSpace`],
//! whether a ray passed through a point (observed free) or not (unknown: unseen, behind a surface,
//! or inside the grasping fingers).
//!
//! **7. Estimate the grasp.** [`estimate_grasp`] turns the registered object pose and the
//! fingertip pose (forward kinematics) into c = <p, α> in a [`crate::geometry::SlidingPlane`], with
//! the registration's covariance carried to (p, α) (the lever arm from the view's centroid to the
//! contact counts; unbounded when degenerate); [`GraspEstimate::covers`] tests a true grasp
//! against its 99 % bound.
//!
//! # Frames
//! Views are in the camera's optical frame; the model and the sliding plane in the object frame;
//! `target_from_source` of a view registered to the model is `object_from_camera`, so
//! `object_in_world = camera_in_world · target_from_source⁻¹`.
//!
//! # Speed
//! `benches/perception.rs` (criterion) and `tools/bench_icp_peers.sh` (the side-by-side table with
//! small_gicp, Open3D and KISS-ICP on the same exported clouds: `bench_peers.py --shape depthview
//! --trans-m 0.01`, a 4,700-point Kinect v2 view of a hammer against a 50,000-point model, guess
//! = identity, 5° and 1 cm off) measure it. Measured on the 2-core development machine while other
//! builds ran (registration only, structures built; median ms, final rotation / translation error):
//!
//! | | 1 thread | 2 threads | error |
//! |---|---|---|---|
//! | **ours**, point-to-plane | 7.6 | 7.5 | 0.024°, 0.175 mm |
//! | small_gicp GICP | 26.2 | 25.9 | 0.055°, 0.120 mm |
//! | small_gicp point-to-plane | 69.9 | 40.0 | 0.029°, 0.169 mm |
//! | Open3D point-to-plane | 68.0 | 72.0 | 0.021°, 0.166 mm |
//! | KISS-ICP | 234 | 207 | 0.060°, 0.460 mm |
//!
//! (On a quieter machine earlier: ours 5.5-7 ms, small_gicp GICP 21 ms, point-to-plane 57 ms.)
//! Other frame costs, 1 thread: filtering + back-projection of a 512×424 frame ≈ 1.2 ms; fusion of
//! one view including its normals ≈ 6 ms; 4,900 bounded nearest-neighbour queries ≈ 1.3 ms with
//! [`VoxelIndex`] against ≈ 16 ms with the hashed `SpatialGrid`.

mod alignment;
mod camera;
mod camera_refinement;
mod clusters;
mod depth_filter;
mod depth_io;
mod filter_mesh;
mod frame;
mod free_space_fit;
mod fusion;
mod grasp;
mod icp;
mod icp_system;
mod observed_space;
pub(crate) mod raster;
mod relocalise;
mod segment;
mod urdf_filter;
mod view_normals;
mod voxel_index;

pub use alignment::alignment_costs;
pub use camera::{CameraConfig, parse_camera_json, read_camera_json};
pub use clusters::{ClusterFilter, drop_small_clusters};
pub use camera_refinement::{CameraCorrection, CameraFit, CameraRefinementConfig, refine_camera_pose};
pub use depth_filter::{BilateralFilter, DepthFilter, Smoothing, back_project, depth_view_cloud, filter_depth};
pub use depth_io::{RawImage, read_depth_frame, read_depth_png, read_mask_png, write_depth_png};
pub(crate) use depth_io::write_png;
pub use filter_mesh::FilterMesh;
pub use free_space_fit::{FreeSpaceFit, FreeSpaceFitConfig, fit_to_free_space, seen_through_fraction};
pub use frame::{CameraIntrinsics, DepthFrame};
pub use fusion::{FusedModel, FusionConfig, FusionReport};
pub use grasp::{CHI2_3DOF_99, GraspEstimate, estimate_grasp, planar_grasp};
pub use icp::{IcpConfig, IcpResult, IcpStatus, IcpTarget, IcpTargetConfig, register};
pub use icp_system::IcpMotion;
pub use relocalise::{RelocaliseConfig, relocalise};
pub use observed_space::{DepthViewSpace, FREE_CLEARANCE_M, HiddenBodies, RobotBody};
pub use segment::{
    CropRegion, Plane, PlaneFit, Segmentation, crop, fit_plane, remove_plane, segment_object,
};
pub use urdf_filter::{PlacedFilterMesh, remove_robot_pixels};
pub use view_normals::{estimate_view_normals, with_view_like_normals};
pub use voxel_index::{IndexedPoint, VoxelIndex};
