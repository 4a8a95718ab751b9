//! The planner: the model it plans on, the slice indices it keeps between plans, and the order of
//! the searches (the paper's greedy Algorithm 3 first, the lattice search when it fails, an
//! explanation when both do).

use super::context::PlanningContext;
use super::continuation::{continued, Continuation};
use super::explain::{Explanation, SearchKind};
use super::index::{IndexSettings, SliceIndex};
use super::spacing;
use super::path::{greedy_path, GreedyFailure};
use super::search::{lattice_search, least_pushes, SearchResult};
use super::slice::{goal_visibility, GoalVisibility, Slice};
use super::observed::ObservedSpace;
use super::{merge, Coverage, GoalContact, Plan, PlanRequest, PlanTask, PlannerConfig, Sequences};
use crate::cloud::{CloudDelta, PointCloud};
use crate::geometry::{wrap_angle, PlanarGrasp, SlidingPlane, Tolerance};
use crate::{Error, Infeasible, Result};
use nalgebra::{Point3, Vector2, Vector3};
use std::sync::Arc;

/// The largest coordinate of a cloud the planner takes, metres.
const MAX_COORDINATE: f64 = 1000.0;

/// How many closing axes a planner keeps an index for (the most recently used).
const KEPT_AXES: usize = 4;

/// What a planner has built and updated (exposed so tests can check that structures are kept;
/// not a timing).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct IndexCounters {
    /// Indices built from the whole cloud.
    pub builds: usize,
    /// Index updates from a [`CloudDelta`].
    pub updates: usize,
    /// Updates whose view reached beyond the index's grid, which then moved onto a larger one
    /// and computed its footprint and surfaces again.
    pub grown: usize,
}

/// Plans on one object model, keeping the slice index of each closing axis it planned for, so a
/// re-plan (the loop re-plans after every push) reads the same structures, and a view added to a
/// fused model updates them rather than rebuilding. Keeping them never changes a result: a plan
/// equals the one a new planner on the same cloud and resolution gives.
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    cloud: Arc<PointCloud>,
    coverage: Coverage,
    cell: f64,
    indices: Vec<SliceIndex>,
    counters: IndexCounters,
    /// What the camera saw of the space around a partial model (module `observed`).
    space: Option<Arc<dyn ObservedSpace>>,
}

impl Planner {
    /// A planner on `cloud` (object frame). The cell size of its slices is fixed here: the
    /// configured `grid_resolution`, coarsened when the cloud's points are sparser (1.5 times
    /// their typical spacing, estimated from the cloud).
    pub fn new(cloud: impl Into<Arc<PointCloud>>, coverage: Coverage, config: PlannerConfig) -> Result<Self> {
        let cloud = cloud.into();
        let cell = spacing::cell_size(&cloud, config.grid_resolution);
        Self::with_cell(cloud, coverage, config, cell)
    }

    /// A planner on a cloud whose producer knows its sample spacing (a fused model's voxel
    /// size), so that the cell size does not depend on an estimate: two planners on models of
    /// the same spacing share it, and an updated index equals a new one.
    pub fn with_sample_spacing(
        cloud: impl Into<Arc<PointCloud>>,
        coverage: Coverage,
        config: PlannerConfig,
        spacing_m: f64,
    ) -> Result<Self> {
        if !(spacing_m.is_finite() && spacing_m >= 0.0) {
            return Err(Error::InvalidConfig(format!("a sample spacing of {spacing_m} m")));
        }
        let cell = spacing::cell_for_spacing(config.grid_resolution, spacing_m);
        Self::with_cell(cloud.into(), coverage, config, cell)
    }

    fn with_cell(cloud: Arc<PointCloud>, coverage: Coverage, config: PlannerConfig, cell: f64) -> Result<Self> {
        config.validate()?;
        let (lo, hi) = cloud.bounds();
        if lo.iter().chain(hi.iter()).any(|c| c.abs() > MAX_COORDINATE) {
            return Err(Error::InvalidCloud(format!(
                "the cloud spans {lo} to {hi}: an object in a gripper lies within {MAX_COORDINATE} m of its frame's origin"
            )));
        }
        Ok(Self { config, cloud, coverage, cell, indices: Vec::new(), counters: IndexCounters::default(), space: None })
    }

    /// The parameters.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The model planned on.
    pub fn cloud(&self) -> &Arc<PointCloud> {
        &self.cloud
    }

    /// The cell size of the slices, metres.
    pub fn resolution(&self) -> f64 {
        self.cell
    }

    /// What has been built and updated so far.
    pub fn counters(&self) -> IndexCounters {
        self.counters
    }

    /// What the camera has seen of the space around a partial model, from now on: plans tell
    /// unknown space from observed free space (module `observed`). The first call drops the
    /// kept indices, whose footprints were closed over the gaps a finger leaves.
    pub fn observe_space(&mut self, space: Arc<dyn ObservedSpace>) {
        if self.space.is_none() {
            self.indices.clear();
        }
        self.space = Some(space);
    }

    /// The observed space the slices read: only a partial model's (a full model has no unseen
    /// space).
    fn read_space(&self) -> Option<&dyn ObservedSpace> {
        self.space.as_deref().filter(|_| self.coverage == Coverage::Partial)
    }

    /// The model grew by a view: `cloud` is the new model and `delta` what changed from the
    /// previous one. Every kept index is updated in place.
    pub fn update_model(&mut self, cloud: impl Into<Arc<PointCloud>>, delta: &CloudDelta) {
        self.cloud = cloud.into();
        if delta.is_empty() {
            return;
        }
        for index in &mut self.indices {
            let grew = index.apply(&delta.removed, &delta.added);
            self.counters.updates += 1;
            self.counters.grown += usize::from(grew);
        }
    }

    /// The index for a closing axis, built when there is none.
    fn index_for(&mut self, axis: &Vector3<f64>) -> usize {
        if let Some(i) = self.indices.iter().position(|index| index.axis() == axis) {
            let index = self.indices.remove(i);
            self.indices.push(index);
        } else {
            if self.indices.len() >= KEPT_AXES {
                self.indices.remove(0);
            }
            let settings = IndexSettings::for_planner(&self.config, self.coverage, self.read_space().is_some());
            self.indices.push(SliceIndex::build(&self.cloud, axis, self.cell, settings));
            self.counters.builds += 1;
        }
        self.indices.len() - 1
    }

    /// The planning context at a contact (the slice through it), for inspecting the rules one by
    /// one.
    pub fn context(&mut self, contact: &Point3<f64>, closing_axis: &Vector3<f64>) -> Result<PlanningContext<'_>> {
        let plane = SlidingPlane::new(*contact, closing_axis)?;
        let i = self.index_for(&plane.normal());
        let slice = self.slice(i, contact);
        Ok(PlanningContext::new(slice, plane, &self.config, None))
    }

    /// The slice of kept index `i` through `contact`, reading the observed space when known.
    fn slice(&self, i: usize, contact: &Point3<f64>) -> Slice<'_> {
        let slice = Slice::new(&self.indices[i], contact, self.config.epsilon, self.config.footprint_push_depth);
        match self.read_space() {
            Some(space) => slice.observing(space),
            None => slice,
        }
    }

    /// Plans the in-hand path from `task.initial` to `task.goal`: lines 1-5 of Algorithm 3
    /// (P_s by eq. 1; A_d and P_d by eq. 2; a visible goal off the sliding area needs a regrasp;
    /// an invisible one is assumed to lie on the plane, free of obstacles, in a partial view, and
    /// is off the object of a full model), then the greedy lines 6-29, then the lattice search.
    pub fn plan(&mut self, task: &PlanTask<'_>) -> Result<Plan> {
        self.plan_continuing(task, None)
    }

    /// [`Planner::plan`], holding on to what a closed loop has left of its previous plan: when
    /// `continuation`, re-anchored on `task.initial` (module `continuation`), passes every rule,
    /// it is the plan (`"search": "continued"`) unless the greedy Algorithm 3 plans in as few
    /// pushes or the lattice search in fewer (bounded by the continuation's count).
    pub fn plan_continuing(&mut self, task: &PlanTask<'_>, continuation: Option<&Continuation>) -> Result<Plan> {
        task.validate()?;
        let plane = SlidingPlane::new(task.initial.contact, &task.initial.closing_axis)?;
        let tolerance = task.tolerance.unwrap_or_else(|| Tolerance::from_paper(self.config.delta, self.config.r_delta));
        let i = self.index_for(&plane.normal());
        let index = &self.indices[i];
        let (contact_uv, contact_height) = index.canonical(&task.initial.contact);
        let max_distance = self.config.max_contact_distance;
        if index.points_within(&contact_uv, contact_height, max_distance).next().is_none() {
            return Err(Error::InvalidGrasp(format!(
                "no cloud point within max_contact_distance {max_distance} m of the contact {}",
                task.initial.contact
            )));
        }
        let (goal_object, goal_plane) = match task.goal.contact {
            GoalContact::Offset(offset) => (plane.to_object(&offset, 0.0), offset),
            GoalContact::Contact(p) => (p, plane.project(&p)),
        };
        let mut slice = self.slice(i, &task.initial.contact);
        match goal_visibility(index, &goal_object, contact_height, self.config.epsilon, tolerance.position) {
            GoalVisibility::OffSlidingArea => return Err(Infeasible::RegraspNeeded.into()),
            GoalVisibility::NotVisible if self.coverage == Coverage::Full => return Err(Infeasible::GoalOffObject.into()),
            // Seen free where the goal is: the object is not there.
            GoalVisibility::NotVisible if slice.observed_free(&goal_plane) => return Err(Infeasible::GoalOffObject.into()),
            // Unknown space is footprint already; without an observed space, a disc is assumed.
            GoalVisibility::NotVisible if slice.observes_space() => {}
            GoalVisibility::NotVisible => slice = slice.assuming_free(goal_plane, tolerance.position),
            GoalVisibility::OnSlidingArea => {}
        }
        let mut config = self.config.clone();
        if task.pusher_side.is_some() {
            config.pusher_side = task.pusher_side;
        }
        let context = PlanningContext::new(slice, plane, &config, task.admissibility);
        let goal = PlanarGrasp::new(goal_plane, task.goal.angle);
        let initial = PlanarGrasp::new(Vector2::zeros(), task.initial.angle);
        let held = continuation.map(|continuation| continued(&context, &initial, &goal, &tolerance, continuation));
        let held = match held {
            None => return new_plan(&context, &initial, &goal, &tolerance, None),
            Some(Err(why)) => {
                tracing::debug!("the previous plan is not continued: {why}");
                return new_plan(&context, &initial, &goal, &tolerance, None);
            }
            Some(Ok(sequences)) => plan_of(plane, initial, goal, sequences, SearchKind::Continued),
        };
        // The paper's greedy plan is kept in as many pushes; a search's only in fewer.
        let pushes = u32::try_from(held.pushes.len()).unwrap_or(u32::MAX);
        match new_plan(&context, &initial, &goal, &tolerance, Some(pushes)) {
            Ok(fresh) if fresh.pushes.len() < held.pushes.len() => Ok(fresh),
            Ok(fresh) if fresh.search == SearchKind::Greedy && fresh.pushes.len() == held.pushes.len() => Ok(fresh),
            _ => Ok(held),
        }
    }
}

/// A plan from `initial` to `goal` by the paper's greedy Algorithm 3 (in fewer pushes by the
/// lattice search when it can), or by the lattice search when the greedy fails, in fewer than
/// `push_bound` pushes when one is given (the search stops there).
fn new_plan(
    context: &PlanningContext<'_>,
    initial: &PlanarGrasp,
    goal: &PlanarGrasp,
    tolerance: &Tolerance,
    push_bound: Option<u32>,
) -> Result<Plan> {
    let (plane, initial, goal) = (context.plane, *initial, *goal);
    let greedy = match greedy_path(context, &initial, &goal, tolerance) {
        Ok(sequences) => {
            let greedy = plan_of(plane, initial, goal, sequences, SearchKind::Greedy);
            return Ok(fewest_pushes(context, greedy, tolerance, push_bound));
        }
        Err(failure) => failure,
    };
    if context.config.max_graph_expansions == 0 {
        return Err(no_plan(context, &initial, &goal, greedy, None));
    }
    let found = lattice_search(context, &initial, &goal, tolerance, context.config.max_graph_expansions, push_bound);
    match found.plan {
        Some(sequences) => Ok(plan_of(plane, initial, goal, sequences, SearchKind::Graph)),
        None => Err(no_plan(context, &initial, &goal, greedy, Some(found))),
    }
}

/// The greedy plan, or the lattice search's when that needs fewer pushes after merging and ends
/// as close to the goal (within [`AS_CLOSE_SLACK_M`] and [`AS_CLOSE_SLACK_RAD`] of the greedy
/// plan's end). Algorithm 3 takes the feasible direction nearest the goal at every step, so a
/// goal between two faces' normals is reached by t_Δ steps that alternate between them, one push
/// each (III-G merges only consecutive steps along one direction); the lattice search, bounded
/// by the greedy plan's push count, takes such steps in runs when the rules allow it. Asked only
/// for the goal's tolerance, its first plan would stop at the tolerance's edge; a greedy plan
/// already in the fewest pushes the goal needs is kept without a search (the paper's behaviour).
/// With `push_bound`, the search looks only for plans in fewer pushes than that too.
fn fewest_pushes(context: &PlanningContext<'_>, greedy: Plan, tolerance: &Tolerance, push_bound: Option<u32>) -> Plan {
    let config = context.config;
    let (start, end, goal) = (&greedy.initial, &greedy.final_grasp, &greedy.goal);
    let pushes = u32::try_from(greedy.pushes.len()).unwrap_or(u32::MAX);
    let bound = push_bound.map_or(pushes, |bound| bound.min(pushes));
    if config.max_graph_expansions == 0 || bound <= least_pushes(tolerance, start, goal) {
        return greedy;
    }
    let as_close = Tolerance {
        position: ((end.contact - goal.contact).norm() + AS_CLOSE_SLACK_M).min(tolerance.position),
        angle: (wrap_angle(end.angle - goal.angle).abs() + AS_CLOSE_SLACK_RAD).min(tolerance.angle),
    };
    let found = lattice_search(context, start, goal, &as_close, config.max_graph_expansions, Some(bound));
    match found.plan.map(|sequences| plan_of(context.plane, *start, *goal, sequences, SearchKind::Graph)) {
        Some(graph) if graph.pushes.len() < greedy.pushes.len() => graph,
        _ => greedy,
    }
}

/// How much further from the goal than the greedy plan a plan in fewer pushes may end, metres.
const AS_CLOSE_SLACK_M: f64 = 0.001;
/// The same for the angle, radians.
const AS_CLOSE_SLACK_RAD: f64 = 0.01;

/// Plans one request on a new planner (nothing kept): [`Planner::plan`].
pub fn in_hand_path(request: &PlanRequest<'_>, config: &PlannerConfig) -> Result<Plan> {
    let mut planner = Planner::new(request.cloud.clone(), request.coverage, config.clone())?;
    planner.plan(&request.task())
}

fn plan_of(plane: SlidingPlane, initial: PlanarGrasp, goal: PlanarGrasp, sequences: Sequences, search: SearchKind) -> Plan {
    let final_grasp = sequences.end(&initial);
    let pushes = merge::executable_pushes(
        &initial,
        &sequences.translations,
        &sequences.rotations,
        &sequences.translation_pushes,
        &sequences.rotation_pushes,
    );
    Plan {
        plane,
        initial,
        goal,
        translations: sequences.translations,
        rotations: sequences.rotations,
        translation_pushes: sequences.translation_pushes,
        rotation_pushes: sequences.rotation_pushes,
        pushes,
        final_grasp,
        iterations: sequences.iterations,
        search,
    }
}

/// The explanation of a failed plan from `initial` to `goal`: where the greedy got stuck, and,
/// when the lattice search ran after it, where that search ended and its plan towards the goal.
fn no_plan(context: &PlanningContext<'_>, initial: &PlanarGrasp, goal: &PlanarGrasp, greedy: GreedyFailure, found: Option<SearchResult>) -> Error {
    let (search, at, nodes_expanded, exhausted, progress) = match found {
        None => (SearchKind::Greedy, greedy.at, 0, false, None),
        Some(found) => {
            let progress = found.closest_path.map(|sequences| plan_of(context.plane, *initial, *goal, sequences, SearchKind::Graph));
            (SearchKind::Graph, found.closest, found.expanded, found.exhausted, progress)
        }
    };
    let explanation = Explanation {
        search,
        at,
        candidates: context.rejections_at(&at, goal),
        greedy_detail: greedy.detail,
        nodes_expanded,
        exhausted,
        search_counts: context.tally.borrow().clone(),
        progress,
    };
    Infeasible::NoPlan(Box::new(explanation)).into()
}
