//! The sliding-plane frame (DESIGN conventions, section III-B).
//!
//! Object-fixed, at p̃0: z = the closing axis z̃; x = the object's x axis projected onto the plane
//! and normalised (the object's y axis instead when |x̂·z̃| > cos 10°); y = z × x. Every 2-D value
//! of the planner is in this frame with its origin at p0.

use crate::{Error, Result};
use nalgebra::{Point3, Unit, Vector2, Vector3};

/// The plane π of in-hand motion through p̃0, orthogonal to the closing axis z̃.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingPlane {
    origin: Point3<f64>,
    x: Vector3<f64>,
    y: Vector3<f64>,
    z: Vector3<f64>,
}

impl SlidingPlane {
    /// The plane frame at `origin` (p̃0) for the closing axis z̃ (any non-zero length).
    pub fn new(origin: Point3<f64>, closing_axis: &Vector3<f64>) -> Result<Self> {
        if !origin.coords.iter().all(|c| c.is_finite()) {
            return Err(Error::InvalidGrasp(format!("contact {origin} is not finite")));
        }
        let z = Unit::try_new(*closing_axis, 1e-12)
            .filter(|z| z.iter().all(|c| c.is_finite()))
            .ok_or_else(|| {
                Error::InvalidGrasp(format!("closing axis {closing_axis} is zero or not finite"))
            })?
            .into_inner();
        let reference =
            if Vector3::x().dot(&z).abs() > 10f64.to_radians().cos() { Vector3::y() } else { Vector3::x() };
        let x = (reference - z * reference.dot(&z)).normalize();
        let y = z.cross(&x);
        Ok(Self { origin, x, y, z })
    }

    /// p̃0, object frame.
    pub fn origin(&self) -> Point3<f64> {
        self.origin
    }

    /// z̃, object frame (unit).
    pub fn normal(&self) -> Vector3<f64> {
        self.z
    }

    /// The plane's x and y axes, object frame (unit).
    pub fn axes(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.x, self.y)
    }

    /// z̃ᵀ(p̃ − p̃0): the signed distance of a point from the plane, along the closing axis
    /// (positive into the object, away from this fingertip).
    pub fn height(&self, point_object: &Point3<f64>) -> f64 {
        self.z.dot(&(point_object - self.origin))
    }

    /// The projection p of p̃ on the plane, in plane coordinates.
    pub fn project(&self, point_object: &Point3<f64>) -> Vector2<f64> {
        let d = point_object - self.origin;
        Vector2::new(self.x.dot(&d), self.y.dot(&d))
    }

    /// The projection of an object-frame direction on the plane, in plane coordinates.
    pub fn project_direction(&self, direction_object: &Vector3<f64>) -> Vector2<f64> {
        Vector2::new(self.x.dot(direction_object), self.y.dot(direction_object))
    }

    /// The object-frame point at plane coordinates `p` and `height` along z̃.
    pub fn to_object(&self, p: &Vector2<f64>, height: f64) -> Point3<f64> {
        self.origin + self.x * p.x + self.y * p.y + self.z * height
    }

    /// The object-frame direction of a plane vector.
    pub fn direction_to_object(&self, v: &Vector2<f64>) -> Vector3<f64> {
        self.x * v.x + self.y * v.y
    }

    /// The same axes with the origin moved to another point (used when re-planning from a new
    /// contact: the frame's axes depend only on z̃).
    pub fn with_origin(&self, origin: Point3<f64>) -> Self {
        Self { origin, ..*self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closing_axis_minus_z_gives_object_x_and_minus_object_y() {
        let plane = SlidingPlane::new(Point3::origin(), &Vector3::new(0.0, 0.0, -1.0)).unwrap();
        let (x, y) = plane.axes();
        assert!((x - Vector3::x()).norm() < 1e-12);
        assert!((y + Vector3::y()).norm() < 1e-12);
    }

    #[test]
    fn closing_axis_near_object_x_uses_object_y() {
        let axis = Vector3::new(1.0, 0.1, 0.0);
        let plane = SlidingPlane::new(Point3::origin(), &axis).unwrap();
        let (x, _) = plane.axes();
        assert!(x.dot(&Vector3::y()) > 0.99);
        assert!(x.dot(&axis.normalize()).abs() < 1e-12);
    }

    #[test]
    fn projection_round_trips_and_zero_axis_is_an_error() {
        let plane = SlidingPlane::new(Point3::new(0.1, 0.2, 0.3), &Vector3::new(0.2, -0.3, 1.0)).unwrap();
        let p = plane.to_object(&Vector2::new(0.01, -0.02), 0.005);
        assert!((plane.project(&p) - Vector2::new(0.01, -0.02)).norm() < 1e-12);
        assert!((plane.height(&p) - 0.005).abs() < 1e-12);
        assert!(SlidingPlane::new(Point3::origin(), &Vector3::zeros()).is_err());
        assert!(SlidingPlane::new(Point3::origin(), &Vector3::new(f64::NAN, 0.0, 1.0)).is_err());
    }
}
