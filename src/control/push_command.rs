//! One push as the controller executes it: the push point and the pusher's direction in the
//! grasping fingertip frame F, the motion after contact, and the pusher poses of the motion
//! sequence (section IV-B) they define. Pusher orientation: x_P = −z_F, z_P = u (module
//! `primitive`).

use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector2, Vector3};

/// What the pusher does after touching: slide the object or turn it (section III-A).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PushMotion {
    /// Move the pusher (and the object) by `distance` m along u, relative to the grasping
    /// fingertip (eq. 3); the object slides in the loosened grasp.
    Translation {
        /// Metres, ≥ 0.
        distance: f64,
    },
    /// Turn the pusher (and the object) by `angle` rad about z_F through F's origin (the
    /// contact axis, eq. 4), right-handed about z_F. This is the object's rotation, i.e. −r of a
    /// finger rotation r (DESIGN signs).
    Rotation {
        /// Radians.
        angle: f64,
    },
}

/// One push, expressed in the grasping fingertip frame F (metres, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushCommand {
    /// The expected contact point on the object's border, F frame (z = height above the sliding
    /// plane, usually about 0).
    pub point_in_fingertip: Point3<f64>,
    /// u: the pusher's motion direction relative to the grasping gripper at the contact, a unit
    /// vector in F's xy plane (for a translation: the object's motion −t).
    pub direction_in_fingertip: Vector2<f64>,
    /// The motion after contact.
    pub motion: PushMotion,
}

impl PushCommand {
    /// A checked push: finite point, direction in F's xy plane (|u_z| ≤ 1e-6 |u|, normalised
    /// here), finite motion, non-negative translation distance.
    pub fn new(
        point_in_fingertip: Point3<f64>,
        direction_in_fingertip: Vector3<f64>,
        motion: PushMotion,
    ) -> Result<Self> {
        let planar = direction_in_fingertip.xy();
        let norm = direction_in_fingertip.norm();
        let value = match motion {
            PushMotion::Translation { distance } => distance,
            PushMotion::Rotation { angle } => angle,
        };
        let valid = point_in_fingertip.coords.iter().all(|c| c.is_finite())
            && norm.is_finite()
            && norm > 1e-12
            && direction_in_fingertip.z.abs() <= 1e-6 * norm
            && value.is_finite()
            && !matches!(motion, PushMotion::Translation { distance } if distance < 0.0);
        if !valid {
            return Err(Error::InvalidConfig(format!(
                "push: need a finite point, a non-zero direction in the fingertip frame's xy plane and a finite motion (distance ≥ 0); got point {point_in_fingertip:?}, direction {direction_in_fingertip:?}, {motion:?}"
            )));
        }
        Ok(Self { point_in_fingertip, direction_in_fingertip: planar / planar.norm(), motion })
    }

    /// A push given in the object frame, as the planner gives it: the push point and the
    /// pusher's direction (object frame) are mapped into F by `object_in_fingertip` (the grasp,
    /// common conventions), and the direction is projected onto F's xy plane (the sliding plane).
    pub fn from_object_frame(
        object_in_fingertip: &Pose,
        point_object: &Point3<f64>,
        direction_object: &Vector3<f64>,
        motion: PushMotion,
    ) -> Result<Self> {
        let direction = object_in_fingertip.rotation * direction_object;
        Self::new(object_in_fingertip * point_object, Vector3::new(direction.x, direction.y, 0.0), motion)
    }

    /// A translational push of `distance` m.
    pub fn translation(
        point_in_fingertip: Point3<f64>,
        direction_in_fingertip: Vector3<f64>,
        distance: f64,
    ) -> Result<Self> {
        Self::new(point_in_fingertip, direction_in_fingertip, PushMotion::Translation { distance })
    }

    /// A rotational push of `angle` rad about z_F.
    pub fn rotation(point_in_fingertip: Point3<f64>, direction_in_fingertip: Vector3<f64>, angle: f64) -> Result<Self> {
        Self::new(point_in_fingertip, direction_in_fingertip, PushMotion::Rotation { angle })
    }

    /// The pose of P in F at the contact: origin at the push point, push orientation (module
    /// doc).
    pub fn contact_pose(&self) -> Pose {
        pusher_pose(self.point_in_fingertip, &self.direction_in_fingertip)
    }

    /// The pose of P in F where the push ends as planned, with the grasping fingertip held still
    /// (a = 1): the contact pose moved `distance` along u, or turned by `angle` about z_F.
    pub fn end_pose(&self) -> Pose {
        match self.motion {
            PushMotion::Translation { distance } => {
                let along = Vector3::new(self.direction_in_fingertip.x, self.direction_in_fingertip.y, 0.0) * distance;
                pusher_pose(self.point_in_fingertip + along, &self.direction_in_fingertip)
            }
            PushMotion::Rotation { angle } => Pose::rotation(Vector3::z() * angle) * self.contact_pose(),
        }
    }

    /// The approach pose of IV-B step 1: the contact pose moved `approach_distance` back along u.
    pub fn approach_pose(&self, approach_distance: f64) -> Pose {
        let back = Vector3::new(self.direction_in_fingertip.x, self.direction_in_fingertip.y, 0.0) * approach_distance;
        pusher_pose(self.point_in_fingertip - back, &self.direction_in_fingertip)
    }
}

/// P in F at `origin` with x_P = −z_F, z_P = u, y_P = z_P × x_P.
fn pusher_pose(origin: Point3<f64>, direction: &Vector2<f64>) -> Pose {
    let z = Vector3::new(direction.x, direction.y, 0.0);
    let x = -Vector3::z();
    let axes = Matrix3::from_columns(&[x, z.cross(&x), z]);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
    Pose::from_parts(Translation3::from(origin.coords), rotation)
}
