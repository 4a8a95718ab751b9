//! Recording tests: the MCAP archive written by `McapRecorder` reads back exactly, lists its
//! topics, and survives being cut off; the Rerun recording draws the robot from its meshes.

mod mcap_roundtrip;
mod mcap_truncated;
mod rerun_robot;
mod ros2_bag;
mod schema_v1;
mod session_events;
