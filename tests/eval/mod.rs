//! The evaluation suite: the tasks it draws and `inhand eval` end to end.

mod command;
mod frozen;
mod shard;
mod tasks;
