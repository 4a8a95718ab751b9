//! The side normals of one cell of the planner's index, summed, so that a face normal over a
//! radius (section III-E's push surface) takes whole cells at once where the radius covers them.

use super::index::IndexedPoint;
use nalgebra::Vector2;

/// One cell's side normals: the sum of the unit in-plane normals of its points whose normal lies
/// near the plane (projection ≥ 0.7), the sum of their heights, and their count.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct CellNormals {
    /// Σ of the unit in-plane normals.
    pub(super) sum: Vector2<f64>,
    /// Σ of their points' canonical heights, metres.
    pub(super) height: f64,
    /// How many.
    pub(super) count: usize,
}

impl CellNormals {
    /// The sums over `points`.
    pub(super) fn of(points: &[IndexedPoint]) -> Self {
        let mut sums = Self::default();
        for point in points {
            sums.add(point);
        }
        sums
    }

    /// Adds a point's normal, when it lies near the plane.
    pub(super) fn add(&mut self, point: &IndexedPoint) {
        if let Some(normal) = point.side_normal {
            self.sum += normal;
            self.height += point.height;
            self.count += 1;
        }
    }

    /// Adds another cell's sums.
    pub(super) fn merge(&mut self, other: &CellNormals) {
        self.sum += other.sum;
        self.height += other.height;
        self.count += other.count;
    }
}
