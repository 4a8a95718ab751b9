//! The simulated lab (issue 3, section V): an object in a YuMi grasp, a pusher, a table, a depth
//! camera by ray casting, and in-hand slip that does not obey the plan.
//!
//! Placeholder guide; see the final version.

mod camera;
mod config;
mod contact;
mod grasp;
mod gripper;
mod noise;
mod objects;
mod push;
mod surface;
mod world;

pub use camera::{CameraConfig, DepthCamera, RenderedFrame};
pub use config::{GripperGeometry, SimConfig};
pub use contact::PusherContact;
pub use grasp::object_in_fingertip;
pub use gripper::{GripperBox, GripperState, SurfaceLabel};
pub use noise::DepthNoise;
pub use objects::{ObjectModel, Part, ProceduralShape};
pub use push::{PlanarMotion, PushErrors};
pub use surface::{settle_on_surface, slide_on_surface, surface_offset, Slide};
pub use world::{PusherStepReport, World};
