//! What the camera has seen of the space around a partial model: section III-D assumes that what
//! a view does not show of the sliding plane is free, but a plan on a view must still tell the
//! object's own border from the edge of what was seen. With an [`ObservedSpace`] the slice
//! distinguishes observed free space (a depth ray passed through it: the object is not there)
//! from unknown space (never seen, or hidden by the fingers):
//!
//! - the fingertip may slide over observed support or unknown space (section III-D), never over
//!   observed free space;
//! - obstacles (eq. 1, the finger-body test) are observed surface only: the model's points;
//! - a push point (III-E) lies on observed surface with observed free space in front of it, so an
//!   occlusion edge or the image border, where the model ends in unknown space, is never a border
//!   of the object.
//!
//! The planner knows no camera: its caller (perception) answers the question.

use nalgebra::Point3;

/// How far past an observed border the first observed free space may lie, metres: depth filters
/// drop a pixel or two at every depth edge (the flying-pixel test), about 3 mm each at 1 m, so the
/// observed surface and the observed free space beyond it are separated by a thin unknown strip.
pub(super) const EDGE_GAP: f64 = 0.006;

/// The caller's knowledge of free space, in the object frame.
pub trait ObservedSpace: std::fmt::Debug + Send + Sync {
    /// Whether a depth frame saw through `point` (object frame, metres): observed free space.
    /// Unknown space (never observed, hidden by the fingers) answers `false`.
    fn is_free(&self, point: &Point3<f64>) -> bool;
}
