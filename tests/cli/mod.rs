//! The `inhand` binary's interface: flags, JSON, exit codes.

mod plan;
mod plan_depth;
