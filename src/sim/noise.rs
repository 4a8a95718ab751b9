//! The depth camera's imperfections (Kinect v2, section V: 512×424, f ≈ 365 px, 0.5-4.5 m, about
//! 1-2 mm of noise at 1 m, readings missing at edges and on dark or shiny surfaces): noise
//! growing with the square of the distance, no reading at grazing incidence, at depth
//! discontinuities (the "flying pixels" a real sensor drops) and outside the working range.

use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The `[camera.noise]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DepthNoise {
    /// σ of the depth at 1 m, metres; σ(z) = sigma_at_1m · z² (z in metres).
    pub sigma_at_1m: f64,
    /// No reading where the angle between the ray and the surface normal exceeds this, degrees.
    pub grazing_limit_deg: f64,
    /// No reading where a 4-neighbour's depth differs by more than this (or has none), metres.
    pub discontinuity_jump: f64,
    /// The working range, metres: nearer or farther surfaces give no reading.
    pub min_range: f64,
    /// See `min_range`.
    pub max_range: f64,
}

impl Default for DepthNoise {
    fn default() -> Self {
        Self { sigma_at_1m: 0.0015, grazing_limit_deg: 78.0, discontinuity_jump: 0.02, min_range: 0.5, max_range: 4.5 }
    }
}

impl DepthNoise {
    /// A camera without noise or dropouts other than the working range (for tests and ground
    /// truth).
    pub fn none() -> Self {
        Self { sigma_at_1m: 0.0, grazing_limit_deg: 90.0, discontinuity_jump: f64::INFINITY, ..Self::default() }
    }

    /// Checks the values.
    pub fn validate(&self) -> Result<()> {
        let ok = self.sigma_at_1m.is_finite()
            && self.sigma_at_1m >= 0.0
            && (0.0..=90.0).contains(&self.grazing_limit_deg)
            && self.discontinuity_jump > 0.0
            && self.min_range.is_finite()
            && self.min_range >= 0.0
            && self.max_range.is_finite()
            && self.max_range > self.min_range;
        if ok { Ok(()) } else { Err(Error::InvalidConfig(format!("unusable camera noise {self:?}"))) }
    }

    /// σ(z), metres.
    pub fn sigma(&self, depth: f64) -> f64 {
        self.sigma_at_1m * depth * depth
    }

    /// Whether a surface seen at this cosine of the incidence angle gives a reading.
    pub fn readable_at_incidence(&self, cos_incidence: f64) -> bool {
        cos_incidence >= self.grazing_limit_deg.to_radians().cos() - 1e-12
    }

    /// Whether a depth is inside the working range.
    pub fn in_range(&self, depth: f64) -> bool {
        (self.min_range..=self.max_range).contains(&depth)
    }
}

/// The random stream of one image row of one frame: a pure function of (seed, frame, row), so a
/// frame renders identically whatever the thread schedule.
pub(super) fn row_rng(seed: u64, frame_index: u64, row: u32) -> ChaCha8Rng {
    let mixed = splitmix64(splitmix64(splitmix64(seed) ^ frame_index) ^ u64::from(row));
    ChaCha8Rng::seed_from_u64(mixed)
}

/// SplitMix64's finaliser: a bijective mix of 64 bits.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
