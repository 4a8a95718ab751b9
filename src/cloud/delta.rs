//! A change to a cloud that grows view by view (the fused object model): the points taken out
//! and the points put in, each with its normal, so that structures kept over the cloud (the
//! planner's index) are updated instead of rebuilt. A point whose average moved is one of each.

use nalgebra::{Point3, Vector3};

/// A point and its normal, when the cloud has normals.
pub type CloudPoint = (Point3<f64>, Option<Vector3<f64>>);

/// Points taken out of a cloud and points put in.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CloudDelta {
    /// Points no longer in the cloud, exactly as they were.
    pub removed: Vec<CloudPoint>,
    /// Points new in the cloud, exactly as they are.
    pub added: Vec<CloudPoint>,
}

impl CloudDelta {
    /// Whether nothing changed.
    pub fn is_empty(&self) -> bool {
        self.removed.is_empty() && self.added.is_empty()
    }
}
