//! Deliberate faults of the simulated lab (the scenario's `[faults]` table), for testing that the
//! loop notices what goes wrong in a real one: frames that arrive empty or half empty, a sudden
//! large slip, a pusher that is not where the controller believes, the object leaving the grasp.
//! They act from outside the push model: the camera's output and [`super::World`]'s state.
//!
//! ```toml
//! [faults]
//! empty_frames = [2]          # captures (0-based) that arrive with no reading at all
//! sparse_frames = [3]         # captures with every other row missing
//! jump_after_pushes = 1       # after the first push, the object slides by jump_m in the hand
//! jump_m = 0.05
//! pusher_offset_after_pushes = 1   # from then on the pusher sits offset_m higher than believed
//! pusher_offset_m = 0.05
//! release_after_pushes = 2    # after the second push, the object falls out of the grasp
//! ```

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The `[faults]` table; every fault is off by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Faults {
    /// Capture indices (0-based) whose frame arrives with no reading (a dropped frame).
    pub empty_frames: Vec<u64>,
    /// Capture indices whose frame has every other row missing (half the pixels).
    pub sparse_frames: Vec<u64>,
    /// After this many completed pushes the object slides suddenly by `jump_m` along the finger.
    pub jump_after_pushes: Option<usize>,
    /// The sudden slide, metres (along F's x axis, stopping at the object's border).
    pub jump_m: f64,
    /// After this many completed pushes the pusher sits `pusher_offset_m` above (world z) where
    /// the controller believes it is, so its pushes miss.
    pub pusher_offset_after_pushes: Option<usize>,
    /// The pusher's offset, metres.
    pub pusher_offset_m: f64,
    /// After this many completed pushes the object falls out of the grasp onto the table.
    pub release_after_pushes: Option<usize>,
}

impl Default for Faults {
    fn default() -> Self {
        Self {
            empty_frames: Vec::new(),
            sparse_frames: Vec::new(),
            jump_after_pushes: None,
            jump_m: 0.05,
            pusher_offset_after_pushes: None,
            pusher_offset_m: 0.05,
            release_after_pushes: None,
        }
    }
}

impl Faults {
    /// Checks that every value is usable.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [("jump_m", self.jump_m), ("pusher_offset_m", self.pusher_offset_m)] {
            if !value.is_finite() || value.abs() > 1.0 {
                return Err(Error::InvalidConfig(format!("faults.{name} = {value} must be finite and within 1 m")));
            }
        }
        Ok(())
    }

    /// What happens to the `index`-th captured frame's depth (`width` values a row).
    pub fn damage_frame(&self, index: u64, depth: &mut [u16], width: usize) {
        if self.empty_frames.contains(&index) {
            depth.fill(0);
        } else if self.sparse_frames.contains(&index) && width > 0 {
            for row in depth.chunks_mut(width).skip(1).step_by(2) {
                row.fill(0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_damaged_only_at_their_indices() {
        let faults = Faults { empty_frames: vec![1], sparse_frames: vec![2], ..Faults::default() };
        let mut depth = vec![7u16; 12];
        faults.damage_frame(0, &mut depth, 3);
        assert!(depth.iter().all(|&d| d == 7));
        faults.damage_frame(2, &mut depth, 3);
        assert_eq!(depth, vec![7, 7, 7, 0, 0, 0, 7, 7, 7, 0, 0, 0]);
        faults.damage_frame(1, &mut depth, 3);
        assert!(depth.iter().all(|&d| d == 0));
    }

    #[test]
    fn a_faults_table_parses_and_bad_values_are_refused() {
        let faults: Faults = toml::from_str("empty_frames = [2]\nrelease_after_pushes = 1").unwrap();
        assert_eq!(faults.empty_frames, vec![2]);
        assert_eq!(faults.release_after_pushes, Some(1));
        assert!(toml::from_str::<Faults>("drop = 1").is_err(), "unknown keys are errors");
        assert!(Faults { jump_m: f64::NAN, ..Faults::default() }.validate().is_err());
    }
}
