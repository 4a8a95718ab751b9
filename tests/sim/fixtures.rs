//! A plug box (120 × 80 × 25 mm, object frame at its centre) grasped from above at the centre of
//! its top face: closing axis −z_object, finger along +x_object. The object frame is aligned
//! with the world, its centre 0.3 m above the base.

use inhand::geometry::{angle_of, Pose, SlidingPlane};
use inhand::nalgebra::{Point3, Rotation3, Translation3, UnitQuaternion, Vector2, Vector3};
use inhand::sim::{object_in_fingertip, ObjectModel, ProceduralShape, PusherStepReport, SimConfig, World};

pub(crate) const HALF_LENGTH: f64 = 0.06;
pub(crate) const HALF_WIDTH: f64 = 0.04;
pub(crate) const HALF_HEIGHT: f64 = 0.0125;

pub(crate) fn object_in_world() -> Pose {
    Pose::translation(0.4, 0.0, 0.3)
}

/// The pusher's fingertip frame at `tip_object` with its fingers pointing along −`away_object`
/// (x_P = `away_object`, towards its base) and z_P = z_object.
pub(crate) fn pusher_at(tip_object: Point3<f64>, away_object: Vector3<f64>) -> Pose {
    let x = away_object.normalize();
    let z = Vector3::z();
    let rotation = Rotation3::from_basis_unchecked(&[x, z.cross(&x), z]);
    object_in_world() * Pose::from_parts(tip_object.coords.into(), UnitQuaternion::from_rotation_matrix(&rotation))
}

/// The plug box grasped at the top face's centre, the pusher at `pusher_in_world`.
pub(crate) fn box_world(config: SimConfig, pusher_in_world: Pose) -> World {
    let grasp = object_in_fingertip(&Point3::new(0.0, 0.0, HALF_HEIGHT), &-Vector3::z(), &Vector3::x()).unwrap();
    let fingertip_in_world = object_in_world() * grasp.inverse();
    World::new(ObjectModel::procedural(ProceduralShape::PlugBox), grasp, fingertip_in_world, pusher_in_world, config)
        .unwrap()
}

/// The planner's view of the world's grasp: contact p and angle α in the sliding plane through
/// `origin_object` (DESIGN conventions).
pub(crate) fn planar_grasp(world: &World, origin_object: Point3<f64>) -> (Vector2<f64>, f64) {
    let grasp = world.object_in_fingertip();
    let closing_axis = grasp.rotation.inverse() * Vector3::z();
    let finger = grasp.rotation.inverse() * Vector3::x();
    let plane = SlidingPlane::new(origin_object, &closing_axis).unwrap();
    (plane.project(&world.contact_in_object()), angle_of(&plane.project_direction(&finger)))
}

/// Moves the pusher by `delta_world` in `steps` equal steps; the steps' reports.
pub(crate) fn translate_in_steps(world: &mut World, delta_world: Vector3<f64>, steps: usize) -> Vec<PusherStepReport> {
    let start = world.pusher_in_world();
    (1..=steps)
        .map(|i| {
            let s = i as f64 / steps as f64;
            world.move_pusher(Translation3::from(delta_world * s) * start)
        })
        .collect()
}

/// Turns the pusher by `angle` about the grasping fingertip's z axis through its origin, in
/// `steps` equal steps.
pub(crate) fn orbit_in_steps(world: &mut World, angle: f64, steps: usize) {
    let start = world.pusher_in_world();
    let fingertip = world.fingertip_in_world();
    for i in 1..=steps {
        let s = i as f64 / steps as f64;
        let orbit = fingertip * Pose::rotation(Vector3::z() * angle * s) * fingertip.inverse();
        world.move_pusher(orbit * start);
    }
}

/// Mean and standard deviation.
pub(crate) fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}
