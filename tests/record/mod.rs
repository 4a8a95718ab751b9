//! Recording tests: the MCAP archive written by `McapRecorder` reads back exactly, lists its
//! topics, and survives being cut off.

mod mcap_roundtrip;
mod mcap_truncated;
mod ros2_bag;
mod schema_v1;
mod session_events;
