//! The sliding area P_s (eq. 1), the goal area P_d and its verdict (eq. 2), and the slice of the
//! model a plan reads: where the fingertip may slide, what would hit the finger, and the
//! footprint whose border receives the pushes (section III-D).
//!
//! A [`Slice`] is the kept [`SliceIndex`] seen from one contact p̃0: plane coordinates are the
//! index's shifted to p0, heights are z̃ᵀ(p̃ − p̃0). A cell is an *obstacle* when a point stands
//! above the sliding area (height < −ε: the surface the fingertip or finger meets first along z̃
//! is not P_s), *support* when it holds a point of P_s (|height| < ε, closed morphologically over
//! sampling gaps) and no obstacle, and in the *footprint* when the index says so. Support is
//! worked out lazily, cell by cell, for the cells a plan asks about.
//!
//! A partial view with an [`ObservedSpace`] also knows which cells of the sliding plane were seen
//! free: the footprint then is the observed object plus everything not seen free (unknown space
//! is assumed free for the fingertip, section III-D), and a border counts only where observed free
//! space lies just beyond it (module `observed`).

use super::explain::Rule;
use super::index::SliceIndex;
use super::surface::BorderSurface;
use super::observed::{ObservedSpace, EDGE_GAP};
use super::Coverage;
use nalgebra::{Point3, Vector2};
use std::cell::{Cell, OnceCell};

/// The verdict of section III-D on the goal area.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalVisibility {
    /// P_d ∩ P_s ≠ ∅: the desired contact is visible and on the sliding area.
    OnSlidingArea,
    /// |P_d| > 0 and P_s ∩ P_d = ∅: regrasp needed.
    OffSlidingArea,
    /// P_d = ∅: not visible (or, for a full model, not on the object).
    NotVisible,
}

/// Classifies the goal area against the sliding area (section III-D, Algorithm 3 lines 1-5) from
/// the index: P_d, the points within δ of p̃_d (eq. 2), and whether one lies in P_s, within ε of
/// the plane at the contact's height `base_height` (eq. 1).
pub(super) fn goal_visibility(index: &SliceIndex, goal_object: &Point3<f64>, base_height: f64, epsilon: f64, delta: f64) -> GoalVisibility {
    let (uv, height) = index.canonical(goal_object);
    let mut visible = false;
    for c in index.grid().cells_near(uv, delta) {
        for p in index.points_in(c) {
            if (p.uv - uv).norm_squared() + (p.height - height).powi(2) <= delta * delta {
                if (p.height - base_height).abs() < epsilon {
                    return GoalVisibility::OnSlidingArea;
                }
                visible = true;
            }
        }
    }
    if visible { GoalVisibility::OffSlidingArea } else { GoalVisibility::NotVisible }
}

/// What a cell of the slice is, for drawing it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SliceCell {
    /// P_s: the fingertip slides there.
    Support,
    /// The object stands above the sliding area there.
    Obstacle,
    /// On the object's footprint, neither (a lower surface, or unseen in a partial view).
    Footprint,
}

/// Support not yet worked out, false, true.
const UNKNOWN: u8 = 0;
const NO: u8 = 1;
const YES: u8 = 2;

/// The slice of the model at one contact (module docs).
#[derive(Debug)]
pub struct Slice<'a> {
    index: &'a SliceIndex,
    /// (u, v) of p0 in the index's canonical coordinates.
    offset: Vector2<f64>,
    /// h of p̃0.
    base_height: f64,
    epsilon: f64,
    /// How far beyond the object's top a face known only from the footprint is pushed
    /// (`PlannerConfig::footprint_push_depth`).
    footprint_push_depth: f64,
    /// A disc (centre, radius; plane frame) assumed to be on the object although unseen: the goal
    /// area when P_d = ∅ in a partial view (section III-D).
    assumed_free: Option<(Vector2<f64>, f64)>,
    /// What the camera saw of the space around a partial view.
    space: Option<&'a dyn ObservedSpace>,
    /// Per cell: whether the sliding plane was observed free there (memoised like support).
    plane_free: Vec<Cell<u8>>,
    raw_support: Vec<Cell<u8>>,
    dilated_support: Vec<Cell<u8>>,
    /// Summed-area table of the obstacle cells ((width + 1) × (height + 1)), built on the
    /// first question about obstacles in a box: it answers "none here" in constant time, which is
    /// the common answer of the finger's collision tests.
    obstacle_sums: OnceCell<Vec<u32>>,
}

impl<'a> Slice<'a> {
    /// The slice of `index` through p̃0 (object frame) with the sliding area's half-thickness ε,
    /// pushing faces known only from the footprint `footprint_push_depth` beyond the top there.
    pub(super) fn new(index: &'a SliceIndex, contact: &Point3<f64>, epsilon: f64, footprint_push_depth: f64) -> Self {
        let (offset, base_height) = index.canonical(contact);
        let n = index.grid().len();
        Self {
            index,
            offset,
            base_height,
            epsilon,
            footprint_push_depth,
            assumed_free: None,
            space: None,
            plane_free: vec![Cell::new(UNKNOWN); n],
            raw_support: vec![Cell::new(UNKNOWN); n],
            dilated_support: vec![Cell::new(UNKNOWN); n],
            obstacle_sums: OnceCell::new(),
        }
    }

    /// The same slice with an unseen disc assumed to be on the object (section III-D).
    pub(super) fn assuming_free(mut self, centre: Vector2<f64>, radius: f64) -> Self {
        self.assumed_free = Some((centre, radius));
        self
    }

    /// The same slice reading what the camera saw of the space around the view.
    pub(super) fn observing(mut self, space: &'a dyn ObservedSpace) -> Self {
        self.space = Some(space);
        self
    }

    /// Whether the slice knows observed free space from unknown space.
    pub fn observes_space(&self) -> bool {
        self.space.is_some()
    }

    /// Whether the sliding plane at `p` (plane frame) was observed free: a depth ray passed
    /// through it. Without an observed space nothing is.
    pub fn observed_free(&self, p: &Vector2<f64>) -> bool {
        match (self.space, self.cell_of(p)) {
            (None, _) => false,
            (Some(_), Some(c)) => self.plane_free_cell(c),
            (Some(space), None) => space.is_free(&self.index.object_point(&(p + self.offset), self.base_height)),
        }
    }

    fn plane_free_cell(&self, c: usize) -> bool {
        let Some(space) = self.space else { return false };
        memo(&self.plane_free[c], || space.is_free(&self.index.object_point(&self.index.grid().center(c), self.base_height)))
    }

    /// The cell side, metres.
    pub fn cell_size(&self) -> f64 {
        self.index.cell_size()
    }

    fn cell_of(&self, p: &Vector2<f64>) -> Option<usize> {
        self.index.grid().index_of(&(p + self.offset))
    }

    /// The centre of cell `c`, plane frame.
    fn center(&self, c: usize) -> Vector2<f64> {
        self.index.grid().center(c) - self.offset
    }

    fn assumed(&self, c: usize) -> bool {
        self.assumed_at(&self.center(c))
    }

    fn assumed_at(&self, p: &Vector2<f64>) -> bool {
        self.assumed_free.is_some_and(|(centre, radius)| (p - centre).norm() <= radius)
    }

    /// The object's footprint, or (with an observed space) space not seen free.
    fn footprint_cell(&self, c: usize) -> bool {
        self.index.in_footprint(c) || self.assumed(c) || (self.space.is_some() && !self.plane_free_cell(c))
    }

    /// Whether the object is, or may be, there at `p` (the footprint, closed; with an observed
    /// space also wherever the plane was not seen free, off the index's grid too).
    pub fn in_footprint(&self, p: &Vector2<f64>) -> bool {
        match self.cell_of(p) {
            Some(c) => self.footprint_cell(c),
            None => self.assumed_at(p) || (self.space.is_some() && !self.observed_free(p)),
        }
    }

    fn obstacle_cell(&self, c: usize) -> bool {
        self.obstacle_height(self.index.min_height(c))
    }

    /// Whether a cell whose lowest point is at `min_height` stands above the sliding area.
    fn obstacle_height(&self, min_height: f64) -> bool {
        min_height - self.base_height < -self.epsilon
    }

    /// Whether the object stands above the sliding area at `p` (it would hit the finger).
    pub fn is_obstacle(&self, p: &Vector2<f64>) -> bool {
        self.cell_of(p).is_some_and(|c| self.obstacle_cell(c))
    }

    fn raw_support(&self, c: usize) -> bool {
        memo(&self.raw_support[c], || {
            let (lo, hi) = (self.base_height - self.epsilon, self.base_height + self.epsilon);
            let points = self.index.points_in(c);
            let first = points.partition_point(|p| p.height <= lo);
            points.get(first).is_some_and(|p| p.height < hi)
        })
    }

    fn dilated_support(&self, c: usize) -> bool {
        memo(&self.dilated_support[c], || self.square(c).any(|d| d.is_some_and(|d| self.raw_support(d))))
    }

    /// P_s closed over one-cell sampling gaps (dilation then erosion with a 3 × 3 square; cells
    /// beyond the grid count as unset), less the obstacles.
    fn support(&self, c: usize) -> bool {
        !self.obstacle_cell(c) && self.square(c).all(|d| d.is_some_and(|d| self.dilated_support(d)))
    }

    fn square(&self, c: usize) -> impl Iterator<Item = Option<usize>> + '_ {
        let grid = self.index.grid();
        (-1..=1).flat_map(move |dj| (-1..=1).map(move |di| grid.offset(c, di, dj)))
    }

    /// The fingertip test of section III-F: the region of P nearest to `p` along z̃ must lie in
    /// P_s. Where the cloud has no data, a full model means "off the object"; a partial view means
    /// "unknown, assumed free" (section III-D) inside the object's footprint, and off the object
    /// outside it.
    pub fn fingertip_admissible(&self, p: &Vector2<f64>) -> bool {
        let Some(c) = self.cell_of(p) else {
            return false;
        };
        let grid = self.index.grid();
        if [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)]
            .into_iter()
            .any(|(di, dj)| grid.offset(c, di, dj).is_some_and(|n| self.obstacle_cell(n)))
        {
            return false;
        }
        self.support(c)
            || (!self.index.has_data(c)
                && self.footprint_cell(c)
                && self.index.settings().coverage == Coverage::Partial)
    }

    /// Centres of the obstacle cells whose centres lie in the box [lo, hi] (plane frame).
    pub fn obstacles_in(&self, lo: &Vector2<f64>, hi: &Vector2<f64>) -> impl Iterator<Item = Vector2<f64>> + '_ {
        let grid = self.index.grid();
        let range = |lo: f64, hi: f64, origin: f64, n: usize| {
            let first = ((lo - origin) / grid.cell() - 0.5).ceil().max(0.0);
            let last = ((hi - origin) / grid.cell() - 0.5).floor().min(n as f64 - 1.0);
            (first as usize, last as isize)
        };
        let corner = grid.center(0) - Vector2::repeat(grid.cell() / 2.0) - self.offset;
        let (i0, i1) = range(lo.x, hi.x, corner.x, grid.width());
        let (j0, j1) = range(lo.y, hi.y, corner.y, grid.height());
        let empty = i1 < i0 as isize || j1 < j0 as isize || self.obstacle_count(i0, j0, i1 as usize, j1 as usize) == 0;
        let (i1, j1) = if empty { (0, 0) } else { (i1 as usize + 1, j1 as usize + 1) };
        let (i0, j0) = if empty { (0, 0) } else { (i0, j0) };
        (j0..j1)
            .flat_map(move |j| (i0..i1).map(move |i| j * grid.width() + i))
            .filter(move |&c| self.obstacle_cell(c))
            .map(move |c| self.center(c))
    }

    /// Obstacle cells with i0 ≤ i ≤ i1 and j0 ≤ j ≤ j1.
    fn obstacle_count(&self, i0: usize, j0: usize, i1: usize, j1: usize) -> u32 {
        let grid = self.index.grid();
        let stride = grid.width() + 1;
        let sums = self.obstacle_sums.get_or_init(|| {
            let mut sums = vec![0u32; stride * (grid.height() + 1)];
            // Row by row: the row's running count on top of the row above.
            for (j, heights) in self.index.min_heights().chunks_exact(grid.width()).enumerate() {
                let (above, below) = sums.split_at_mut((j + 1) * stride);
                let (previous, row) = (&above[j * stride..], &mut below[..stride]);
                let mut run = 0;
                for (i, &height) in heights.iter().enumerate() {
                    run += u32::from(self.obstacle_height(height));
                    row[i + 1] = previous[i + 1] + run;
                }
            }
            sums
        });
        let at = |i: usize, j: usize| sums[j * stride + i];
        at(i1 + 1, j1 + 1) + at(i0, j0) - at(i0, j1 + 1) - at(i1 + 1, j0)
    }

    /// Where the ray from `from` along unit `direction` leaves the footprint: the last footprint
    /// sample before the first gap (samples before the ray first enters the footprint, such as
    /// the occluded region under a fingertip, are skipped). With an observed space the ray leaves
    /// the object only into observed free space, within [`EDGE_GAP`] of the last observed
    /// footprint sample: unknown space in between is crossed (the region the fingers hide), and a
    /// ray that ends in unknown space, or reaches observed free space through unknown space
    /// alone, has no known border ([`Rule::BorderUnobserved`]).
    pub fn footprint_exit(&self, from: &Vector2<f64>, direction: &Vector2<f64>) -> Result<Vector2<f64>, Rule> {
        let step = self.cell_size() * 0.5;
        let grid = self.index.grid();
        let max_steps = (grid.width() + grid.height()) * 2;
        if self.space.is_some() {
            return self.observed_exit(from, direction, step, max_steps);
        }
        let mut last_inside = None;
        for s in 0..max_steps {
            let p = from + direction * (s as f64 * step);
            let cell = self.cell_of(&p);
            match (cell.is_some_and(|c| self.footprint_cell(c)), last_inside) {
                (true, _) => last_inside = Some(p),
                (false, Some(inside)) => return Ok(inside),
                (false, None) if cell.is_none() => return Err(Rule::NoBorder),
                (false, None) => {}
            }
        }
        last_inside.ok_or(Rule::NoBorder)
    }

    fn observed_exit(&self, from: &Vector2<f64>, direction: &Vector2<f64>, step: f64, max_steps: usize) -> Result<Vector2<f64>, Rule> {
        let mut last_seen: Option<Vector2<f64>> = None;
        let mut crossed_unknown = false;
        for s in 0..max_steps {
            let p = from + direction * (s as f64 * step);
            if self.cell_of(&p).is_some_and(|c| self.index.in_footprint(c)) {
                last_seen = Some(p);
            } else if self.observed_free(&p) {
                return match last_seen {
                    Some(seen) if (p - seen).norm() <= EDGE_GAP + step => Ok(seen),
                    Some(_) => Err(Rule::BorderUnobserved),
                    // The ray left the object somewhere in the unknown space it crossed (the
                    // region the fingers hide around the contact).
                    None if crossed_unknown => Err(Rule::BorderUnobserved),
                    None => Err(Rule::NoBorder),
                };
            } else {
                crossed_unknown = true;
            }
        }
        Err(Rule::BorderUnobserved)
    }

    /// Whether observed free space lies within [`EDGE_GAP`] beyond the border point `at` along its
    /// outward `normal` (always, without an observed space).
    fn seen_beyond(&self, at: &Vector2<f64>, normal: &Vector2<f64>) -> bool {
        if self.space.is_none() {
            return true;
        }
        let step = self.cell_size();
        let probes = ((EDGE_GAP + step) / step).ceil() as usize;
        (1..=probes).any(|k| self.observed_free(&(at + normal * (k as f64 * step))))
    }

    /// The outward normal of the surface pushed at a border point `at`, and the height to push it
    /// at, along z̃ from the plane (the face's mean height, or just beyond the top seen there when
    /// only the footprint is known); `None` at corners and away from the border.
    pub fn surface_at(&self, at: &Vector2<f64>) -> Option<(Vector2<f64>, f64)> {
        let c = self.cell_of(at)?;
        let surface = self.index.surface(c)?;
        Some((surface.normal, self.push_height(c, &surface)))
    }

    /// The height along z̃ from the plane at which the pusher meets the face at border cell `c`:
    /// the face's mean height, or, where only the footprint is known, `footprint_push_depth`
    /// beyond the object's top there (the lowest height of the points in and around the cell:
    /// the surface nearest the finger's side, which need not be the sliding plane's).
    fn push_height(&self, c: usize, surface: &BorderSurface) -> f64 {
        if let Some(h) = surface.height {
            return h - self.base_height;
        }
        let top = self.square(c).flatten().map(|d| self.index.min_height(d)).fold(f64::INFINITY, f64::min);
        let top = if top.is_finite() { top - self.base_height } else { 0.0 };
        top + self.footprint_push_depth
    }

    /// The footprint's border where it has a surface (and, with an observed space, observed free
    /// space beyond it): (point, outward normal, height), plane frame, in cell order.
    pub fn border(&self) -> impl Iterator<Item = (Vector2<f64>, Vector2<f64>, f64)> + '_ {
        self.index.border().iter().filter_map(move |&c| {
            let surface = self.index.surface(c)?;
            let point = self.center(c);
            self.seen_beyond(&point, &surface.normal)
                .then(|| (point, surface.normal, self.push_height(c, &surface)))
        })
    }
}

impl Slice<'_> {
    /// Every cell that is support, obstacle or footprint, with its centre (plane frame).
    pub fn cells(&self) -> impl Iterator<Item = (Vector2<f64>, SliceCell)> + '_ {
        (0..self.index.grid().len()).filter_map(move |c| {
            let kind = if self.obstacle_cell(c) {
                SliceCell::Obstacle
            } else if self.support(c) {
                SliceCell::Support
            } else if self.footprint_cell(c) {
                SliceCell::Footprint
            } else {
                return None;
            };
            Some((self.center(c), kind))
        })
    }
}

fn memo(cell: &Cell<u8>, compute: impl FnOnce() -> bool) -> bool {
    match cell.get() {
        UNKNOWN => {
            let value = compute();
            cell.set(if value { YES } else { NO });
            value
        }
        value => value == YES,
    }
}
