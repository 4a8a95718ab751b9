//! The Kinect v2's time-of-flight artefacts beyond its noise and dropouts (issue 16, item 4): the
//! `[camera.artefacts]` table. A time-of-flight pixel integrates the light returned over its whole
//! footprint, so
//! - where the footprint straddles a depth edge it reads a depth between the two surfaces — the
//!   "flying pixels" (Fankhauser et al., "Kinect v2 for mobile robot navigation: evaluation and
//!   modeling", ICAR 2015, section IV-D; Sarbolandi et al., "Kinect range sensing: structured-light
//!   versus time-of-flight Kinect", CVIU 2015, section 5.7 "mixed pixels");
//! - in a concave corner, light reflected off one face reaches the other and returns late: the
//!   depth reads too far (multipath; Sarbolandi et al. section 5.6, Fankhauser et al. section IV-C);
//! - the whole frame's depth wanders from frame to frame (the temporal error; Fankhauser et al.
//!   section IV-B measure its spread against the per-pixel noise).
//!
//! None of the papers gives a per-pixel probability of mixing, a gain of the multipath bias or a
//! frame-wide jitter as a single number; each default below says what was chosen and why.

use crate::{Error, Result};
use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The `[camera.artefacts]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KinectArtefacts {
    /// Probability that a pixel on a depth discontinuity reads a depth mixed between its two
    /// sides (uniformly between them) instead of no reading. Default 0.5, chosen: both papers show
    /// mixed pixels along every object edge after the driver's own filtering, about half of the
    /// edge pixels in Sarbolandi et al.'s fig. 14; no rate is published.
    pub flying_pixel_probability: f64,
    /// Multipath: the bias added to a reading is this fraction of how deep the pixel lies in a
    /// concave corner (how far behind the chord between its neighbours at `multipath_radius_px`
    /// it sits). Default 0.5, chosen: Sarbolandi et al. measure multipath errors of several
    /// millimetres up to centimetres in corners, growing with the corner's depth.
    pub multipath_gain: f64,
    /// The largest multipath bias, metres (default 0.01, the order of the corner errors in
    /// Sarbolandi et al. section 5.6).
    pub multipath_max_m: f64,
    /// The neighbourhood radius of the concavity test, pixels (default 6: about 5 mm at 0.8 m).
    pub multipath_radius_px: usize,
    /// σ of one depth offset shared by every pixel of a frame, drawn per frame, metres. Default
    /// 0.0005, chosen: Fankhauser et al. report a temporal spread of about 1 mm or less within the
    /// working range, of which this is the part common to the whole frame.
    pub temporal_jitter_m: f64,
}

impl Default for KinectArtefacts {
    fn default() -> Self {
        Self {
            flying_pixel_probability: 0.5,
            multipath_gain: 0.5,
            multipath_max_m: 0.01,
            multipath_radius_px: 6,
            temporal_jitter_m: 0.0005,
        }
    }
}

/// A chord whose ends differ from the pixel by more than this crosses a depth edge, not a
/// corner, metres.
const CORNER_MAX_STEP_M: f64 = 0.03;

/// The neighbour offsets (Δrow, Δcol) of the concavity test: opposite pairs along four directions.
const CHORDS: [(isize, isize); 4] = [(0, 1), (1, 0), (1, 1), (1, -1)];

impl KinectArtefacts {
    /// A camera without these artefacts.
    pub fn none() -> Self {
        Self { flying_pixel_probability: 0.0, multipath_gain: 0.0, multipath_max_m: 0.0, multipath_radius_px: 1, temporal_jitter_m: 0.0 }
    }

    /// Every value finite and in its range.
    pub fn validate(&self) -> Result<()> {
        let checks = [
            ("flying_pixel_probability", (0.0..=1.0).contains(&self.flying_pixel_probability)),
            ("multipath_gain", self.multipath_gain.is_finite() && self.multipath_gain >= 0.0),
            ("multipath_max_m", self.multipath_max_m.is_finite() && self.multipath_max_m >= 0.0),
            ("multipath_radius_px", (1..=64).contains(&self.multipath_radius_px)),
            ("temporal_jitter_m", self.temporal_jitter_m.is_finite() && self.temporal_jitter_m >= 0.0),
        ];
        match checks.iter().find(|(_, ok)| !ok) {
            Some((key, _)) => Err(Error::InvalidConfig(format!("[camera.artefacts] {key} is out of range in {self:?}"))),
            None => Ok(()),
        }
    }

    /// The frame's shared depth offset, metres.
    pub(super) fn frame_offset(&self, rng: &mut impl Rng) -> f64 {
        let gaussian: f64 = rng.sample(StandardNormal);
        self.temporal_jitter_m * gaussian
    }

    /// What a pixel on a depth edge reads instead of nothing: with probability
    /// `flying_pixel_probability`, a depth uniformly between its own surface and the one across
    /// the edge (`None` when it reads nothing, or the other side has no surface).
    pub(super) fn flying_depth(&self, own: f64, across: f64, rng: &mut impl Rng) -> Option<f64> {
        if self.flying_pixel_probability <= 0.0 || !across.is_finite() {
            return None;
        }
        let (draw, mix): (f64, f64) = (rng.random(), rng.random());
        (draw < self.flying_pixel_probability).then(|| own + mix * (across - own))
    }

    /// The multipath bias of every pixel (row-major; `depth` is the noiseless depth along the
    /// optical axis, infinite where nothing was hit): `multipath_gain` times the largest amount by
    /// which the pixel lies behind the chord between two opposite neighbours at
    /// `multipath_radius_px` on the same continuous surface (no step over [`CORNER_MAX_STEP_M`]
    /// between them), capped at `multipath_max_m`. Empty when the gain is zero.
    pub(super) fn multipath_bias(&self, depth: &[f64], width: usize) -> Vec<f64> {
        if self.multipath_gain <= 0.0 || self.multipath_max_m <= 0.0 || width == 0 {
            return Vec::new();
        }
        let height = depth.len() / width;
        let r = self.multipath_radius_px as isize;
        let at = |row: isize, col: isize| {
            let inside = (0..height as isize).contains(&row) && (0..width as isize).contains(&col);
            inside.then(|| depth[row as usize * width + col as usize]).filter(|z| z.is_finite())
        };
        (0..depth.len())
            .into_par_iter()
            .map(|i| {
                let (row, col) = ((i / width) as isize, (i % width) as isize);
                let z = depth[i];
                if !z.is_finite() {
                    return 0.0;
                }
                let valley = CHORDS
                    .iter()
                    .filter_map(|&(dr, dc)| {
                        let (a, b) = (at(row - r * dr, col - r * dc)?, at(row + r * dr, col + r * dc)?);
                        let continuous = (a - z).abs() <= CORNER_MAX_STEP_M && (b - z).abs() <= CORNER_MAX_STEP_M;
                        continuous.then(|| z - 0.5 * (a + b))
                    })
                    .fold(0.0, f64::max);
                (self.multipath_gain * valley).min(self.multipath_max_m)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn a_concave_corner_reads_farther_and_a_flat_or_convex_surface_does_not() {
        let artefacts = KinectArtefacts { multipath_radius_px: 2, ..KinectArtefacts::default() };
        // A V-shaped valley along the columns: depth grows by 4 mm per pixel towards column 5.
        let width = 11;
        let valley: Vec<f64> = (0..width * 5).map(|i| 1.02 - 0.004 * ((i % width) as f64 - 5.0).abs()).collect();
        let bias = artefacts.multipath_bias(&valley, width);
        // Behind its chord by 8 mm at the bottom of the V: half of it, 4 mm.
        assert!((bias[2 * width + 5] - 0.004).abs() < 1e-9, "{}", bias[2 * width + 5]);
        // On the V's straight flank, nothing.
        assert!(bias[2 * width + 2].abs() < 1e-9);
        let ridge: Vec<f64> = valley.iter().map(|z| 2.0 - z).collect();
        assert!(artefacts.multipath_bias(&ridge, width).iter().all(|b| *b == 0.0));
        assert!(KinectArtefacts::none().multipath_bias(&valley, width).is_empty());
    }

    #[test]
    fn flying_pixels_lie_between_the_two_sides_and_only_as_often_as_configured() {
        let artefacts = KinectArtefacts { flying_pixel_probability: 0.3, ..KinectArtefacts::default() };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let readings: Vec<Option<f64>> = (0..4000).map(|_| artefacts.flying_depth(0.8, 1.0, &mut rng)).collect();
        let flying: Vec<f64> = readings.iter().flatten().copied().collect();
        let rate = flying.len() as f64 / readings.len() as f64;
        assert!((rate - 0.3).abs() < 0.03, "rate {rate}");
        assert!(flying.iter().all(|z| (0.8..=1.0).contains(z)));
        assert_eq!(artefacts.flying_depth(0.8, f64::INFINITY, &mut rng), None);
        assert!(KinectArtefacts { flying_pixel_probability: 1.5, ..KinectArtefacts::default() }.validate().is_err());
    }
}
