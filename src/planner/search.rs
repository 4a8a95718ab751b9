//! The lattice search run when the greedy Algorithm 3 fails: complete at the paper's resolution.
//!
//! A configuration is a contact in the sliding plane and a finger angle. Configurations are told
//! apart on a lattice: contacts by the cell of spacing t_Δ they fall in, angles in steps of r_Δ
//! from α_d (so that the angle lattice holds α_d, and r⁰ of Algorithm 3, which turns from α0
//! towards α_d in steps of r_Δ, lands on it), and the last push's kind and heading (two
//! rotations in a row are one rotation: Algorithm 3 alternates r and t; arrivals along different
//! headings have different next pushes).
//!
//! An edge is one push under the paper's rules: a rotation by a multiple of r_Δ (to another
//! lattice angle) that sweeps a free sector (III-F) and has a rotational push point (III-E-2), or
//! a translation along a candidate direction of the whole circle (d turned in steps of r_Δ, the
//! border normals, the directions to border points facing the contact) in steps of t_Δ, each
//! step with a feasible translational push (III-E-1) and an admissible segment (III-F): steps
//! along one direction merge into one push (III-G), so one edge runs as far as the steps stay
//! feasible and reaches every configuration on the way.
//!
//! The search is A* on (pushes, path length, turned angle), with the admissible heuristics "one
//! push if the contact is not within the tolerance, one if the angle is not" and "the distance
//! to the goal area": the first plan found has the fewest pushes after merging, then the
//! shortest path. Edges are evaluated lazily, when
//! the search takes them from its queue: checking them is the cost. "Infeasible" means every
//! reachable configuration was expanded.

use super::context::PlanningContext;
use super::explain::{Rejection, Rule};
use super::push::{PushPoint, RotationPushPoints};
use super::Sequences;
use crate::geometry::{angle_between, wrap_angle, PlanarGrasp, Tolerance};
use nalgebra::Vector2;
use std::cell::OnceCell;
use std::rc::Rc;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// The angle key of α0 (not on the lattice unless it happens to be).
const START_ANGLE: i32 = i32::MIN;

/// What the search found.
#[derive(Debug)]
pub(super) struct SearchResult {
    /// The plan's sequences, when one was found.
    pub plan: Option<Sequences>,
    /// Configurations expanded.
    pub expanded: usize,
    /// Whether the search stopped because nothing was left to expand.
    pub exhausted: bool,
    /// The plan's end; without a plan, the expanded configuration closest to the goal among
    /// those reached by pushes that each end nearer it ([`Search::nearest_by_nearing_pushes`]).
    pub closest: PlanarGrasp,
    /// When no plan was found: the sequences that reach `closest`, when it is at least one
    /// lattice step nearer the goal than the start ([`Search::progress_step`]).
    pub closest_path: Option<Sequences>,
}

/// Lexicographic cost: pushes, then translation length, then turned angle.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cost {
    pushes: u32,
    length: f64,
    turn: f64,
}

impl Cost {
    fn cmp(&self, other: &Self) -> Ordering {
        self.pushes
            .cmp(&other.pushes)
            .then(self.length.total_cmp(&other.length))
            .then(self.turn.total_cmp(&other.turn))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Key {
    cell: (i64, i64),
    angle: i32,
    last: LastPush,
}

/// The last push's kind and direction, part of a configuration's key: arrivals along different
/// directions are different configurations (their next pushes differ: going on along the same
/// direction merges into the last push).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum LastPush {
    None,
    Rotation,
    /// The direction's angle in bins of r_Δ / 2.
    Translation(i32),
}

#[derive(Debug, Clone)]
enum Move {
    Rotation(f64, PushPoint),
    Translation(Vec<(Vector2<f64>, PushPoint)>),
}

/// The steps of one translation edge, whose pushes the caller (the arm's reach: the costly
/// check) is asked about only when an arrival on the edge is taken from the queue: most
/// arrivals never are. Each step's answer is kept for the later arrivals of the same edge.
#[derive(Debug)]
struct Walk {
    direction: Vector2<f64>,
    /// The grasp before each step and its push.
    steps: Vec<(PlanarGrasp, PushPoint)>,
    admitted: Vec<OnceCell<bool>>,
}

#[derive(Debug)]
struct Node {
    grasp: PlanarGrasp,
    angle: i32,
    cost: Cost,
    parent: Option<usize>,
    arrived_by: Option<Move>,
    /// The rotational push points here, counter-clockwise and clockwise, once asked for.
    rotation_points: [OnceCell<RotationPushPoints>; 2],
}

impl Node {
    fn new(grasp: PlanarGrasp, angle: i32, cost: Cost, parent: Option<usize>, arrived_by: Option<Move>) -> Self {
        Self { grasp, angle, cost, parent, arrived_by, rotation_points: [OnceCell::new(), OnceCell::new()] }
    }
}

#[derive(Debug)]
enum Entry {
    /// A configuration reached by a checked edge (its first `steps` steps of `walk`, when a
    /// translation, still to be admitted by the caller), waiting to be expanded.
    Arrival(Node, Option<(Rc<Walk>, usize)>),
    /// An edge from an expanded node, not yet checked.
    Rotation { from: usize, rotation: f64, angle: i32 },
    Translation { from: usize, direction: Vector2<f64> },
}

struct Queued {
    priority: Cost,
    order: u64,
    entry: Entry,
}

impl PartialEq for Queued {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Queued {
    /// Reversed, so the max-heap pops the cheapest first; ties in insertion order.
    fn cmp(&self, other: &Self) -> Ordering {
        other.priority.cmp(&self.priority).then(other.order.cmp(&self.order))
    }
}

struct Search<'c, 'a> {
    context: &'c PlanningContext<'a>,
    start: PlanarGrasp,
    goal: PlanarGrasp,
    tolerance: Tolerance,
    nodes: Vec<Node>,
    closed: HashMap<Key, usize>,
    queue: BinaryHeap<Queued>,
    order: u64,
    angle_steps: i32,
}

/// Runs the lattice search from `initial` to `goal` (module docs), expanding at most `budget`
/// configurations, for a plan of fewer than `push_bound` pushes when one is given (the search
/// stops once every configuration left in its queue needs at least that many).
pub(super) fn lattice_search(
    context: &PlanningContext<'_>,
    initial: &PlanarGrasp,
    goal: &PlanarGrasp,
    tolerance: &Tolerance,
    budget: usize,
    push_bound: Option<u32>,
) -> SearchResult {
    let mut search = Search {
        context,
        start: *initial,
        goal: *goal,
        tolerance: *tolerance,
        nodes: Vec::new(),
        closed: HashMap::new(),
        queue: BinaryHeap::new(),
        order: 0,
        angle_steps: (std::f64::consts::PI / context.config.r_delta).floor() as i32,
    };
    let angle = search.angle_key_of(initial.angle).unwrap_or(START_ANGLE);
    let start = Node::new(*initial, angle, Cost { pushes: 0, length: 0.0, turn: 0.0 }, None, None);
    search.push_arrival(start, None);
    let mut expanded = 0;
    while let Some(Queued { entry, priority, .. }) = search.queue.pop() {
        if push_bound.is_some_and(|bound| priority.pushes >= bound) {
            return search.failed(expanded, false);
        }
        match entry {
            Entry::Arrival(node, walk) => {
                let key = search.key_of(&node);
                if search.closed.contains_key(&key) {
                    continue;
                }
                if let Some((walk, steps)) = walk {
                    if !search.admitted(&walk, steps) {
                        continue;
                    }
                }
                if expanded >= budget {
                    return search.failed(expanded, false);
                }
                expanded += 1;
                let reached = search.tolerance.reached(&node.grasp, &search.goal);
                let index = search.nodes.len();
                search.closed.insert(key, index);
                search.nodes.push(node);
                if reached {
                    let closest = search.nodes[index].grasp;
                    return SearchResult { plan: Some(search.sequences(index)), expanded, exhausted: false, closest, closest_path: None };
                }
                search.expand(index);
            }
            Entry::Rotation { from, rotation, angle } => search.take_rotation(from, rotation, angle),
            Entry::Translation { from, direction } => search.take_translation(from, &direction),
        }
    }
    search.failed(expanded, true)
}

/// The fewest pushes that can take `grasp` to `goal`: one if the contact is not within the
/// tolerance, one if the angle is not.
pub(super) fn least_pushes(tolerance: &Tolerance, grasp: &PlanarGrasp, goal: &PlanarGrasp) -> u32 {
    u32::from(!tolerance.position_reached(grasp, goal)) + u32::from(!tolerance.angle_reached(grasp.angle, goal.angle))
}

impl Search<'_, '_> {
    /// The result of a search that found no plan: where it came closest to the goal by pushes
    /// that each end nearer it ([`Search::nearest_by_nearing_pushes`]; node 0 is the start, and
    /// there are none when nothing was expanded).
    fn failed(&self, expanded: usize, exhausted: bool) -> SearchResult {
        let Some(closest) = self.nearest_by_nearing_pushes() else {
            return SearchResult { plan: None, expanded, exhausted, closest: self.start, closest_path: None };
        };
        let node = &self.nodes[closest];
        let nearer = self.distance_to_goal(&self.start) - self.distance_to_goal(&node.grasp);
        let closest_path = (nearer >= self.progress_step()).then(|| self.sequences(closest));
        SearchResult { plan: None, expanded, exhausted, closest: node.grasp, closest_path }
    }

    /// The expanded node nearest the goal among those whose every push, from the start, ended
    /// nearer the goal than it began. A loop that executes only the first push of the path to it
    /// and plans again (closed loop) then nears the goal with every push; the path to the
    /// nearest node of all may turn away first (a detour around a collision), and each re-plan
    /// from the turned grasp may start another detour. Parents are expanded before their
    /// children, so one pass in expansion order tells each node's path.
    fn nearest_by_nearing_pushes(&self) -> Option<usize> {
        let distances: Vec<f64> = self.nodes.iter().map(|node| self.distance_to_goal(&node.grasp)).collect();
        let mut nearing = vec![false; self.nodes.len()];
        let mut nearest: Option<(f64, usize)> = None;
        for (i, (node, &distance)) in self.nodes.iter().zip(&distances).enumerate() {
            nearing[i] = node.parent.is_none_or(|p| nearing[p] && distance < distances[p]);
            if nearing[i] && nearest.is_none_or(|(d, _)| distance < d) {
                nearest = Some((distance, i));
            }
        }
        nearest.map(|(_, i)| i)
    }

    /// The least progress towards the goal worth pushing for when the goal is out of reach: one
    /// step of the lattice, t_Δ or a turn of r_Δ (weighted by the finger's length, as
    /// [`Search::distance_to_goal`] weighs angles).
    fn progress_step(&self) -> f64 {
        let config = &self.context.config;
        config.t_delta.min(config.r_delta * config.finger_length)
    }

    /// The lattice index of `angle` (α_d + k r_Δ), if it is on the lattice.
    fn angle_key_of(&self, angle: f64) -> Option<i32> {
        let k = (wrap_angle(angle - self.goal.angle) / self.context.config.r_delta).round() as i32;
        (wrap_angle(self.lattice_angle(k) - angle).abs() < 1e-9).then_some(k)
    }

    fn lattice_angle(&self, k: i32) -> f64 {
        wrap_angle(self.goal.angle + k as f64 * self.context.config.r_delta)
    }

    fn key_of(&self, node: &Node) -> Key {
        let t = self.context.config.t_delta;
        let cell = ((node.grasp.contact.x / t).round() as i64, (node.grasp.contact.y / t).round() as i64);
        let last = match &node.arrived_by {
            None => LastPush::None,
            Some(Move::Rotation(..)) => LastPush::Rotation,
            Some(Move::Translation(steps)) => {
                let d = steps[0].0;
                LastPush::Translation((d.y.atan2(d.x) / (0.5 * self.context.config.r_delta)).round() as i32)
            }
        };
        Key { cell, angle: node.angle, last }
    }

    /// How far a configuration is from the goal, angle weighted by the finger's length.
    fn distance_to_goal(&self, grasp: &PlanarGrasp) -> f64 {
        (grasp.contact - self.goal.contact).norm()
            + wrap_angle(grasp.angle - self.goal.angle).abs() * self.context.config.finger_length
    }

    /// The admissible estimate of the pushes left.
    fn pushes_left(&self, grasp: &PlanarGrasp) -> u32 {
        least_pushes(&self.tolerance, grasp, &self.goal)
    }

    fn enqueue(&mut self, priority: Cost, entry: Entry) {
        self.order += 1;
        self.queue.push(Queued { priority, order: self.order, entry });
    }

    /// The admissible estimate of the path length left: the distance to the goal area.
    fn length_left(&self, grasp: &PlanarGrasp) -> f64 {
        ((grasp.contact - self.goal.contact).norm() - self.tolerance.position).max(0.0)
    }

    fn push_arrival(&mut self, node: Node, walk: Option<(Rc<Walk>, usize)>) {
        let priority = Cost {
            pushes: node.cost.pushes + self.pushes_left(&node.grasp),
            length: node.cost.length + self.length_left(&node.grasp),
            turn: node.cost.turn,
        };
        self.enqueue(priority, Entry::Arrival(node, walk));
    }

    /// Whether the caller admits the first `steps` steps of `walk` (asked once per step).
    fn admitted(&self, walk: &Walk, steps: usize) -> bool {
        let context = self.context;
        (0..steps).all(|i| {
            *walk.admitted[i].get_or_init(|| {
                let (grasp, point) = &walk.steps[i];
                context.rejected(context.admit_translation(grasp, point, &walk.direction)).is_ok()
            })
        })
    }

    /// Queues every edge of an expanded node, unchecked.
    fn expand(&mut self, index: usize) {
        let node = &self.nodes[index];
        let (grasp, cost, angle) = (node.grasp, node.cost, node.angle);
        // Two rotations in a row are one rotation.
        let after_rotation = matches!(node.arrived_by, Some(Move::Rotation(..)));
        let position_left = u32::from(!self.tolerance.position_reached(&grasp, &self.goal));
        // Every edge's arrivals are at least this far from the goal area, by the triangle
        // inequality: a lower bound on their length estimate.
        let cost = Cost { length: cost.length + self.length_left(&grasp), ..cost };
        if !after_rotation {
            let free = self.context.finger.free_rotations(&self.context.slice, &grasp);
            for k in -self.angle_steps..=self.angle_steps {
                if k == angle {
                    continue;
                }
                let rotation = wrap_angle(self.lattice_angle(k) - grasp.angle);
                if rotation.abs() < 1e-12 {
                    continue;
                }
                if !free.allows(rotation) {
                    self.context.tally.borrow_mut().add(Rule::SweepCollides);
                    continue;
                }
                let priority = Cost { pushes: cost.pushes + 1 + position_left, turn: cost.turn + rotation.abs(), ..cost };
                self.enqueue(priority, Entry::Rotation { from: index, rotation, angle: k });
            }
        }
        let angle_left = u32::from(!self.tolerance.angle_reached(grasp.angle, self.goal.angle));
        let to_goal = self.goal.contact - grasp.contact;
        let towards = to_goal.try_normalize(1e-9).unwrap_or_else(|| grasp.finger_direction());
        let previous = match &self.nodes[index].arrived_by {
            Some(Move::Translation(steps)) => steps.first().map(|(t, _)| *t),
            _ => None,
        };
        for direction in self.context.candidate_directions(&grasp.contact, &towards) {
            // Going on along the last push's direction is that push, made longer.
            if previous.is_some_and(|t| angle_between(&t, &direction) < 1e-9) {
                continue;
            }
            let priority = Cost { pushes: cost.pushes + 1 + angle_left, ..cost };
            self.enqueue(priority, Entry::Translation { from: index, direction });
        }
    }

    /// A rotation edge (its sector was checked when it was queued): its push point.
    fn take_rotation(&mut self, from: usize, rotation: f64, angle: i32) {
        let context = self.context;
        let node = &self.nodes[from];
        let (grasp, cost) = (node.grasp, node.cost);
        let sense = usize::from(rotation < 0.0);
        let points = node.rotation_points[sense].get_or_init(|| context.rotation_push_points(&grasp, rotation.signum(), 0));
        let Ok(push) = context.rejected(context.admitted_rotation_push(&grasp, rotation, points)) else { return };
        let turned = PlanarGrasp::new(grasp.contact, grasp.angle + rotation);
        let cost = Cost { pushes: cost.pushes + 1, turn: cost.turn + rotation.abs(), ..cost };
        self.push_arrival(Node::new(turned, angle, cost, Some(from), Some(Move::Rotation(rotation, push))), None);
    }

    /// Walks along `direction` in steps of t_Δ while each step's push is feasible and its segment
    /// admissible; every configuration on the way is an arrival of the same push. The caller's
    /// say on the steps' pushes is asked when an arrival is taken from the queue.
    fn take_translation(&mut self, from: usize, direction: &Vector2<f64>) {
        let (grasp, cost, angle) = (self.nodes[from].grasp, self.nodes[from].cost, self.nodes[from].angle);
        let context = self.context;
        let t_delta = context.config.t_delta;
        let to_goal = self.goal.contact - grasp.contact;
        let towards_goal = to_goal.try_normalize(1e-9).is_some_and(|u| angle_between(&u, direction) < 1e-9);
        let mut steps: Vec<(PlanarGrasp, PushPoint)> = Vec::new();
        let mut ends: Vec<Vector2<f64>> = Vec::new();
        let mut contact = grasp.contact;
        for _ in 0..context.config.max_iterations {
            let here = PlanarGrasp::new(contact, grasp.angle);
            let step_length = if towards_goal { t_delta.min((self.goal.contact - contact).norm()) } else { t_delta };
            if step_length < 1e-9 {
                break;
            }
            let next = contact + direction * step_length;
            let checked = context
                .translation_push_point(&here, direction)
                .and_then(|push| context.segment_admissible(&contact, &next, grasp.angle).map(|()| push).map_err(Rejection::by));
            let push = match checked {
                Ok(push) => push,
                Err(rejection) => {
                    if steps.is_empty() {
                        context.tally.borrow_mut().add(rejection.rule);
                    }
                    break;
                }
            };
            steps.push((here, push));
            ends.push(next);
            contact = next;
            if towards_goal && self.tolerance.position_reached(&PlanarGrasp::new(contact, grasp.angle), &self.goal) {
                break;
            }
        }
        let admitted = (0..steps.len()).map(|_| OnceCell::new()).collect();
        let walk = Rc::new(Walk { direction: *direction, steps, admitted });
        let mut length = 0.0;
        let mut start = grasp.contact;
        for (i, end) in ends.iter().enumerate() {
            length += (end - start).norm();
            start = *end;
            let moves = walk.steps[..=i].iter().zip(&ends).map(|((before, push), end)| (end - before.contact, *push)).collect();
            let arrival_cost = Cost { pushes: cost.pushes + 1, length: cost.length + length, ..cost };
            let arrival =
                Node::new(PlanarGrasp::new(*end, grasp.angle), angle, arrival_cost, Some(from), Some(Move::Translation(moves)));
            self.push_arrival(arrival, Some((walk.clone(), i + 1)));
        }
    }

    /// The sequences T, R, P_ct, P_cr of the path to node `index`.
    fn sequences(&self, index: usize) -> Sequences {
        let mut moves = Vec::new();
        let mut at = Some(index);
        while let Some(i) = at {
            if let Some(m) = &self.nodes[i].arrived_by {
                moves.push(m.clone());
            }
            at = self.nodes[i].parent;
        }
        moves.reverse();
        let mut trace = Sequences::default();
        let mut pending: (f64, Option<PushPoint>) = (0.0, None);
        for m in moves {
            match m {
                Move::Rotation(r, push) => pending = (r, Some(push)),
                Move::Translation(steps) => {
                    for (t, push) in steps {
                        trace.rotations.push(pending.0);
                        trace.rotation_pushes.push(pending.1);
                        pending = (0.0, None);
                        trace.translations.push(t);
                        trace.translation_pushes.push(push);
                    }
                }
            }
        }
        trace.rotations.push(pending.0);
        trace.rotation_pushes.push(pending.1);
        trace.iterations = self.nodes.len();
        trace
    }
}
