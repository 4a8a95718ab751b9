//! Random tasks on an object: an initial grasp c0 = <p0, α0> and a desired grasp cd on its
//! surface, drawn around the scenario's own grasp (the closing axis z̃ it states is how the object
//! is held) where the finger can touch and the gripper can hold the object. [`draw_tasks`] keeps
//! the reachable ones: the planner, with the settings the loop plans with, finds a plan for them
//! on the object's full model and the simulated gripper can hold the object there;
//! [`draw_candidates`] keeps what its caller says (the planning census keeps them all).

use crate::geometry::{unit_at, wrap_angle, ObjectGrasp, SlidingPlane};
use crate::planner::{Goal, GoalContact, PlanTask, Planner};
use crate::scenario::Scenario;
use crate::sim::ObjectModel;
use crate::{Error, Result};
use nalgebra::{Point3, Unit, Vector2, Vector3};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::TriMesh;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// What a task asks of the grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskKind {
    /// Slide the contact; keep the finger's angle.
    Translation,
    /// Turn the finger about the contact.
    Rotation,
    /// Both.
    TranslationAndRotation,
}

impl TaskKind {
    /// The kinds in turn, so any number of tasks mixes them evenly.
    fn of_index(index: usize) -> Self {
        [Self::Translation, Self::Rotation, Self::TranslationAndRotation][index % 3]
    }
}

/// One drawn task, in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalTask {
    /// Its number among the object's tasks (0, 1, …).
    pub index: usize,
    /// What it asks.
    pub kind: TaskKind,
    /// c0.
    pub grasp: ObjectGrasp,
    /// p_d − p0 in the sliding plane at p̃0, metres.
    pub goal_offset: Vector2<f64>,
    /// α_d, radians.
    pub goal_angle: f64,
}

impl EvalTask {
    /// The in-plane distance from p0 to p_d, metres.
    pub fn translation_m(&self) -> f64 {
        self.goal_offset.norm()
    }

    /// |wrap(α_d − α0)|, radians.
    pub fn rotation_rad(&self) -> f64 {
        wrap_angle(self.goal_angle - self.grasp.angle).abs()
    }

    /// The task as the planner takes it.
    pub fn plan_task(&self) -> PlanTask<'static> {
        PlanTask {
            initial: self.grasp,
            goal: Goal { contact: GoalContact::Offset(self.goal_offset), angle: self.goal_angle },
            tolerance: None,
            pusher_side: None,
            admissibility: None,
        }
    }
}

/// The sizes of the tasks drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskRanges {
    /// Translations are drawn uniformly in this range, metres (the lower end above the reached
    /// test's δ, so that no task starts reached).
    pub translation_m: (f64, f64),
    /// Rotations, radians (the lower end above r_Δ / 2).
    pub rotation_rad: (f64, f64),
    /// A contact is only where the surface faces the finger: the angle between the outward normal
    /// and −z̃ is at most this, radians.
    pub max_contact_tilt_rad: f64,
    /// The object's width along z̃ at the start and at the goal must be at most this, metres
    /// (the fingers must hold it at both).
    pub max_grasp_width_m: f64,
    /// Candidates drawn per task wanted before the object is reported short of tasks.
    pub attempts_per_task: usize,
}

impl Default for TaskRanges {
    fn default() -> Self {
        Self {
            translation_m: (0.03, 0.08),
            rotation_rad: (0.25, 1.2),
            max_contact_tilt_rad: 0.5,
            max_grasp_width_m: 2.0 * crate::control::yumi::FINGER_STROKE,
            attempts_per_task: 40,
        }
    }
}

/// The tasks drawn for one object.
#[derive(Debug, Clone)]
pub struct DrawnTasks {
    /// The reachable tasks found (fewer than asked when candidates ran out).
    pub tasks: Vec<EvalTask>,
    /// Candidates drawn in all.
    pub candidates: usize,
}

/// Draws `count` reachable tasks for the scenario's object, deterministically from `seed`.
/// `solvable` says whether a candidate is kept, given the draw's planner ([`task_planner`]): the
/// simulated lab can hold the object in its grasp and the loop's first plan, with the pushing
/// arm's reach there, finds a plan.
pub fn draw_tasks(
    scenario: &Scenario,
    count: usize,
    seed: u64,
    ranges: &TaskRanges,
    solvable: &mut dyn FnMut(&mut Planner, &EvalTask) -> bool,
) -> Result<DrawnTasks> {
    let mut planner = task_planner(scenario)?;
    draw_candidates(scenario, count, seed, ranges, &mut |task| solvable(&mut planner, task))
}

/// The planner a task draw plans with: the loop's settings ([`crate::session::loop_planner`]) on
/// the object's full model, so that a task kept is one the loop's planner can solve.
pub fn task_planner(scenario: &Scenario) -> Result<Planner> {
    let config = crate::session::loop_planner(&crate::session::SessionConfig::default(), &scenario.planner);
    Planner::new(scenario.object.cloud()?, scenario.object.coverage, config)
}

/// Draws candidates for the scenario's object, deterministically from `seed`, until `keep` has
/// accepted `count` of them or the attempts run out.
pub fn draw_candidates(
    scenario: &Scenario,
    count: usize,
    seed: u64,
    ranges: &TaskRanges,
    keep: &mut dyn FnMut(&EvalTask) -> bool,
) -> Result<DrawnTasks> {
    let model = scenario.object.model()?.ok_or_else(|| {
        Error::file(&scenario.path, "eval needs an object with a surface ([object] mesh or shape)")
    })?;
    let surface = Surface::new(&model, *scenario.grasp.closing_axis, ranges.max_contact_tilt_rad);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ stable_hash(&scenario.name));
    let mut tasks = Vec::with_capacity(count);
    let mut candidates = 0;
    while tasks.len() < count && candidates < count.max(1) * ranges.attempts_per_task {
        candidates += 1;
        let Some(task) = candidate(&surface, tasks.len(), ranges, scenario.planner.epsilon, &mut rng) else { continue };
        if keep(&task) {
            tasks.push(task);
        }
    }
    Ok(DrawnTasks { tasks, candidates })
}

/// One candidate task: a contact where the finger can touch, an angle, and a goal on the same
/// slice of the object.
fn candidate(surface: &Surface<'_>, index: usize, ranges: &TaskRanges, slice: f64, rng: &mut ChaCha8Rng) -> Option<EvalTask> {
    let contact = surface.random_contact(rng)?;
    let fits = |point: &Point3<f64>| surface.width_at(point).is_some_and(|w| w <= ranges.max_grasp_width_m);
    if !fits(&contact) {
        return None;
    }
    let closing_axis = Unit::new_normalize(surface.closing_axis);
    let angle = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let plane = SlidingPlane::new(contact, &closing_axis).ok()?;
    let kind = TaskKind::of_index(index);
    let goal_offset = match kind {
        TaskKind::Rotation => Vector2::zeros(),
        TaskKind::Translation | TaskKind::TranslationAndRotation => {
            let distance = rng.random_range(ranges.translation_m.0..=ranges.translation_m.1);
            let heading = unit_at(rng.random_range(-std::f64::consts::PI..std::f64::consts::PI));
            let target = plane.to_object(&(heading * distance), 0.0);
            let goal = surface.contact_below(&target)?;
            if plane.height(&goal).abs() > slice || !fits(&goal) {
                return None;
            }
            plane.project(&goal)
        }
    };
    let rotation = match kind {
        TaskKind::Translation => 0.0,
        TaskKind::Rotation | TaskKind::TranslationAndRotation => {
            let size = rng.random_range(ranges.rotation_rad.0..=ranges.rotation_rad.1);
            if rng.random_bool(0.5) { size } else { -size }
        }
    };
    let grasp = ObjectGrasp { contact, closing_axis, angle };
    Some(EvalTask { index, kind, grasp, goal_offset, goal_angle: wrap_angle(angle + rotation) })
}

/// The object's surface as the finger closing along z̃ meets it.
struct Surface<'a> {
    mesh: &'a TriMesh,
    closing_axis: Vector3<f64>,
    min_facing: f64,
    /// The two axes across z̃, and the object's half extents along them.
    across: [Vector3<f64>; 2],
    centre: Point3<f64>,
    half_extents: [f64; 2],
    reach: f64,
}

impl<'a> Surface<'a> {
    fn new(model: &'a ObjectModel, closing_axis: Vector3<f64>, max_tilt: f64) -> Self {
        let mesh = model.mesh();
        let closing_axis = closing_axis.normalize();
        let helper = if closing_axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let u = closing_axis.cross(&helper).normalize();
        let v = closing_axis.cross(&u);
        let aabb = mesh.local_aabb();
        let centre = aabb.center();
        let half = aabb.half_extents();
        let extent_along = |axis: &Vector3<f64>| axis.abs().dot(&half);
        Self {
            mesh,
            closing_axis,
            min_facing: max_tilt.cos(),
            across: [u, v],
            centre,
            half_extents: [extent_along(&u), extent_along(&v)],
            reach: 2.0 * half.norm() + 0.01,
        }
    }

    /// A point of the surface the finger can rest on, uniformly across the object's outline.
    fn random_contact(&self, rng: &mut ChaCha8Rng) -> Option<Point3<f64>> {
        let a = rng.random_range(-1.0..=1.0) * self.half_extents[0];
        let b = rng.random_range(-1.0..=1.0) * self.half_extents[1];
        self.contact_below(&(self.centre + self.across[0] * a + self.across[1] * b))
    }

    /// Where the finger, closing along z̃ through `point`, first touches the object, if the
    /// surface there faces it.
    fn contact_below(&self, point: &Point3<f64>) -> Option<Point3<f64>> {
        let along = self.closing_axis.dot(&(point - self.centre));
        let start = point - self.closing_axis * (along + self.reach);
        let ray = Ray::new(start, self.closing_axis);
        let hit = self.mesh.cast_local_ray_and_get_normal(&ray, 2.0 * self.reach, true)?;
        (hit.normal.dot(&-self.closing_axis) >= self.min_facing).then(|| ray.point_at(hit.time_of_impact))
    }

    /// The object's thickness along z̃ through a surface point: from it to where the other finger
    /// closing against z̃ would touch.
    fn width_at(&self, contact: &Point3<f64>) -> Option<f64> {
        let start = contact + self.closing_axis * self.reach;
        let ray = Ray::new(start, -self.closing_axis);
        let far_side = ray.point_at(self.mesh.cast_local_ray(&ray, 2.0 * self.reach, true)?);
        Some((far_side - contact).dot(&self.closing_axis))
    }
}

/// A hash of a name that does not change between runs or Rust versions (FNV-1a), so each object
/// gets its own tasks from one seed.
fn stable_hash(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |hash, byte| (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn task_kinds_alternate() {
        let kinds: Vec<_> = (0..4).map(TaskKind::of_index).collect();
        assert_eq!(kinds, [TaskKind::Translation, TaskKind::Rotation, TaskKind::TranslationAndRotation, TaskKind::Translation]);
    }

    #[test]
    fn names_hash_apart_and_stably() {
        assert_ne!(stable_hash("paper_hammer"), stable_hash("paper_spatula"));
        assert_eq!(stable_hash(""), 0xcbf2_9ce4_8422_2325);
    }
}
