//! # inhand — dual-arm in-hand manipulation from visual feedback
//!
//! An implementation of *Dual-Arm In-Hand Manipulation Using Visual Feedback* (sections III-IV):
//! from a full or partial object point cloud, an initial grasp c0 = <p0, α0> and a desired grasp
//! cd, [`planner::in_hand_path`] (Algorithm 3) produces the sequence of rotations and translations
//! and the push points that realise them.
//!
//! Frames and units follow the conventions of `DESIGN.md` (metres, radians, seconds; frames named
//! in identifiers). `nalgebra` and `parry3d` (f64) are re-exported so users never fight version
//! skew.

pub use nalgebra;
pub use parry3d_f64 as parry3d;

pub mod cli;
pub mod cloud;
pub mod control;
pub mod error;
pub mod eval;
pub mod files;
pub mod geometry;
pub mod perception;
pub mod planner;
pub mod record;
pub mod scenario;
pub mod session;
pub mod sim;

pub use error::{Error, Infeasible, Result};
