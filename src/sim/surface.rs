//! Keeping the fingertip on the object: after a move the contact is put back on the object's
//! slice (the surface within the slice half-thickness ε of the fingertip along z̃), and a slide
//! that would leave the slice is stopped at the object's border (issue 3: a push can never slide
//! the finger off the object).

use super::push::PlanarMotion;
use crate::geometry::Pose;
use nalgebra::{Point3, Vector3};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::TriMesh;

/// Bisection steps locating the border along a slide (2⁻⁴⁰ of the step: far below a nanometre).
const BORDER_BISECTIONS: usize = 40;

/// Where the object's surface is under the fingertip: the offset along z_F from F's origin to the
/// first surface met by the line through F's origin along z_F, searched within ±`half_thickness`
/// (positive: the surface is further along z_F than the fingertip), or `None` when the slice has
/// no surface there.
pub fn surface_offset(mesh: &TriMesh, object_in_fingertip: &Pose, half_thickness: f64) -> Option<f64> {
    // A ray through a shared edge or vertex may slip between its triangles: retry nudged ones.
    let nudges = [[0.0, 0.0], [EDGE_NUDGE, 0.0], [-EDGE_NUDGE, 0.0], [0.0, EDGE_NUDGE], [0.0, -EDGE_NUDGE]];
    nudges.iter().find_map(|[x, y]| {
        let ray = Ray::new(Point3::new(*x, *y, -half_thickness), Vector3::z());
        mesh.cast_ray(object_in_fingertip, &ray, 2.0 * half_thickness, false).map(|toi| toi - half_thickness)
    })
}

/// Sideways offset of the retried rays, metres.
const EDGE_NUDGE: f64 = 1e-9;

/// The grasp moved along z_F so that F's origin lies on the surface of the slice, or `None` when
/// there is no surface under the fingertip.
pub fn settle_on_surface(mesh: &TriMesh, object_in_fingertip: &Pose, half_thickness: f64) -> Option<Pose> {
    let offset = surface_offset(mesh, object_in_fingertip, half_thickness)?;
    Some(Pose::translation(0.0, 0.0, -offset) * object_in_fingertip)
}

/// The outcome of a slide that keeps the fingertip on the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slide {
    /// The new grasp, object in F, with F's origin on the surface.
    pub object_in_fingertip: Pose,
    /// The part of the object motion that was applied (the whole of it unless stopped).
    pub applied: PlanarMotion,
    /// Whether the slide was stopped at the object's border.
    pub stopped_at_border: bool,
}

/// Moves the object by `motion` (in F) from the grasp `object_in_fingertip` (whose contact is on
/// the surface), keeping the contact on the slice; when the full motion would put the fingertip
/// off the object, the largest fraction of it that keeps it on is applied (found by bisection,
/// assuming the slide leaves the object once).
pub fn slide_on_surface(mesh: &TriMesh, object_in_fingertip: &Pose, motion: &PlanarMotion, half_thickness: f64) -> Slide {
    let moved = |s: f64| settle_on_surface(mesh, &(motion.scaled(s).to_pose() * object_in_fingertip), half_thickness);
    if let Some(full) = moved(1.0) {
        return Slide { object_in_fingertip: full, applied: *motion, stopped_at_border: false };
    }
    let (mut on, mut off) = (0.0, 1.0);
    let mut best = *object_in_fingertip;
    for _ in 0..BORDER_BISECTIONS {
        let mid = 0.5 * (on + off);
        match moved(mid) {
            Some(pose) => {
                on = mid;
                best = pose;
            }
            None => off = mid,
        }
    }
    Slide { object_in_fingertip: best, applied: motion.scaled(on), stopped_at_border: true }
}
