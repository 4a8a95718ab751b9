//! The evaluation suite: the tasks it draws and `inhand eval` end to end.

mod command;
mod shard;
mod tasks;
