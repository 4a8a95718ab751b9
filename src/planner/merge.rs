//! The executable push list of section III-G: consecutive translations along the same direction
//! are merged into one push (the rotations between them are zero) and zero rotations are dropped,
//! so N ≤ 2K − 1 pushes remain.

use super::push::PushPoint;
use super::{Push, PushMotion};
use crate::geometry::PlanarGrasp;
use nalgebra::Vector2;

/// Directions closer than this (radians) count as the same push direction.
const SAME_DIRECTION: f64 = 1e-9;

/// Interleaves R and T (r⁰, t⁰, r¹, …) into pushes, merging and dropping as section III-G says.
pub(super) fn executable_pushes(
    initial: &PlanarGrasp,
    translations: &[Vector2<f64>],
    rotations: &[f64],
    translation_pushes: &[PushPoint],
    rotation_pushes: &[Option<PushPoint>],
) -> Vec<Push> {
    let mut pushes: Vec<Push> = Vec::new();
    let mut grasp = *initial;
    for k in 0..rotations.len() {
        if let (r, Some(point)) = (rotations[k], rotation_pushes[k]) {
            if r != 0.0 {
                pushes.push(Push { motion: PushMotion::Rotation(r), point, before: grasp });
                grasp = PlanarGrasp::new(grasp.contact, grasp.angle + r);
            }
        }
        let Some(t) = translations.get(k) else { break };
        let merged = match pushes.last_mut() {
            Some(Push { motion: PushMotion::Translation(previous), .. })
                if crate::geometry::angle_between(previous, t) < SAME_DIRECTION =>
            {
                *previous += t;
                true
            }
            _ => false,
        };
        if !merged {
            pushes.push(Push { motion: PushMotion::Translation(*t), point: translation_pushes[k], before: grasp });
        }
        grasp = PlanarGrasp::new(grasp.contact + t, grasp.angle);
    }
    pushes
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    fn point() -> PushPoint {
        PushPoint {
            point_plane: Vector2::zeros(),
            point_object: Point3::origin(),
            direction_plane: -Vector2::x(),
            normal_plane: Vector2::x(),
        }
    }

    #[test]
    fn same_direction_translations_merge_and_zero_rotations_drop() {
        let start = PlanarGrasp::new(Vector2::zeros(), 0.0);
        let t = [Vector2::new(0.01, 0.0), Vector2::new(0.01, 0.0), Vector2::new(0.0, 0.01)];
        let r = [0.0, 0.0, 0.0, 0.2];
        let pushes = executable_pushes(&start, &t, &r, &[point(); 3], &[None, None, None, Some(point())]);
        assert_eq!(pushes.len(), 3);
        assert_eq!(pushes[0].motion, PushMotion::Translation(Vector2::new(0.02, 0.0)));
        assert_eq!(pushes[1].motion, PushMotion::Translation(Vector2::new(0.0, 0.01)));
        assert_eq!(pushes[1].before.contact, Vector2::new(0.02, 0.0));
        assert_eq!(pushes[2].motion, PushMotion::Rotation(0.2));
        assert!(pushes.len() <= 2 * t.len() + 1);
    }

    #[test]
    fn a_rotation_between_same_direction_translations_prevents_merging() {
        let start = PlanarGrasp::new(Vector2::zeros(), 0.0);
        let t = [Vector2::new(0.01, 0.0), Vector2::new(0.01, 0.0)];
        let r = [0.0, 0.17, 0.0];
        let pushes = executable_pushes(&start, &t, &r, &[point(); 2], &[None, Some(point()), None]);
        let kinds: Vec<bool> = pushes.iter().map(|p| matches!(p.motion, PushMotion::Rotation(_))).collect();
        assert_eq!(kinds, vec![false, true, false]);
    }
}
