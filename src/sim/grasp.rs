//! Building the grasp `object_in_fingertip` from what a scenario states in the object frame: the
//! contact p̃, the closing axis z̃ and the finger direction (common conventions: z_F = z̃,
//! x_F = the finger direction, y_F = z_F × x_F).

use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The grasp mapping object coordinates to the fingertip frame F whose origin is `contact_object`,
/// whose z axis is `closing_axis_object` and whose x axis is `finger_direction_object` made
/// orthogonal to it (object-frame vectors of any non-zero length).
pub fn object_in_fingertip(
    contact_object: &Point3<f64>,
    closing_axis_object: &Vector3<f64>,
    finger_direction_object: &Vector3<f64>,
) -> Result<Pose> {
    let finite = contact_object.iter().chain(closing_axis_object.iter()).chain(finger_direction_object.iter());
    if !finite.into_iter().all(|c| c.is_finite()) {
        return Err(Error::InvalidGrasp("grasp contact or axes are not finite".into()));
    }
    let z = closing_axis_object
        .try_normalize(1e-12)
        .ok_or_else(|| Error::InvalidGrasp("the closing axis is zero".into()))?;
    let x = (finger_direction_object - z * z.dot(finger_direction_object))
        .try_normalize(1e-9)
        .ok_or_else(|| Error::InvalidGrasp("the finger direction is along the closing axis".into()))?;
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let fingertip_in_object = Pose::from_parts(
        Translation3::from(contact_object.coords),
        UnitQuaternion::from_rotation_matrix(&rotation),
    );
    Ok(fingertip_in_object.inverse())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grasp_maps_contact_to_origin_and_axes_to_fingertip_axes() {
        let contact = Point3::new(0.01, 0.02, 0.03);
        let grasp = object_in_fingertip(&contact, &Vector3::new(0.0, 0.0, -2.0), &Vector3::new(1.0, 0.0, 0.3)).unwrap();
        assert!((grasp * contact).coords.norm() < 1e-12);
        assert!((grasp.rotation * Vector3::new(0.0, 0.0, -1.0) - Vector3::z()).norm() < 1e-12);
        assert!((grasp.rotation * Vector3::x() - Vector3::x()).norm() < 1e-12);
        assert!(object_in_fingertip(&contact, &Vector3::z(), &Vector3::z()).is_err());
        assert!(object_in_fingertip(&contact, &Vector3::zeros(), &Vector3::x()).is_err());
    }
}
