//! Recording tests: the MCAP archive written by `McapRecorder` reads back exactly, lists its
//! topics, and survives being cut off.

mod mcap_roundtrip;
mod mcap_truncated;
mod session_events;
