//! The sliding area P_s (eq. 1), the goal area A_d and P_d (eq. 2), and the planar maps the
//! planner queries: where the fingertip may slide, what would hit the finger, and the object's
//! footprint whose border receives the pushes (section III-D).
//!
//! Every cloud point is projected on the plane π and binned in square cells by its height
//! z̃ᵀ(p̃ − p̃0). A cell is an *obstacle* when a point stands above the sliding area (height < −ε:
//! the surface the fingertip or finger meets first along z̃ is not P_s), *support* when it holds a
//! point of P_s (|height| < ε) and no obstacle, and in the *footprint* when any point projects
//! into it. Gaps from sparse sampling in the support and the footprint are closed
//! morphologically and holes in the footprint filled; obstacles are never closed over.

use super::Coverage;
use crate::cloud::PointCloud;
use crate::geometry::SlidingPlane;
use nalgebra::{Point3, Vector2};

/// Indices of the points of P within ε of the plane π (eq. 1).
pub fn sliding_area(cloud: &PointCloud, plane: &SlidingPlane, epsilon: f64) -> Vec<usize> {
    (0..cloud.len()).filter(|&i| plane.height(&cloud.points()[i]).abs() < epsilon).collect()
}

/// Indices of the points of P in the goal area A_d, the ball of radius δ about p̃_d (eq. 2).
pub fn goal_area(cloud: &PointCloud, goal_object: &Point3<f64>, delta: f64) -> Vec<usize> {
    (0..cloud.len()).filter(|&i| (cloud.points()[i] - goal_object).norm() <= delta).collect()
}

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

/// Classifies the goal area against the sliding area (section III-D, Algorithm 3 lines 1-5).
pub fn goal_visibility(
    cloud: &PointCloud,
    plane: &SlidingPlane,
    goal_object: &Point3<f64>,
    epsilon: f64,
    delta: f64,
) -> GoalVisibility {
    let in_goal = goal_area(cloud, goal_object, delta);
    if in_goal.is_empty() {
        GoalVisibility::NotVisible
    } else if in_goal.iter().any(|&i| plane.height(&cloud.points()[i]).abs() < epsilon) {
        GoalVisibility::OnSlidingArea
    } else {
        GoalVisibility::OffSlidingArea
    }
}

/// Planar maps of the cloud around the plane π.
#[derive(Debug, Clone)]
pub struct SliceMap {
    origin: Vector2<f64>,
    cell: f64,
    width: usize,
    height: usize,
    coverage: Coverage,
    has_data: Vec<bool>,
    support: Vec<bool>,
    obstacle: Vec<bool>,
    footprint: Vec<bool>,
    /// CSR lists of the points projecting into each cell.
    cell_start: Vec<u32>,
    cell_points: Vec<u32>,
}

/// The surface of the cloud near a border point (section III-E's opposite surface).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurfaceNear {
    /// One face: its outward in-plane normal and the mean height of its points.
    Face {
        /// Unit normal, sliding-plane frame.
        normal: Vector2<f64>,
        /// Mean height z̃ᵀ(p̃ − p̃0) of the face's points, metres.
        height: f64,
    },
    /// Surfaces whose normals disagree (a corner): no direction to push along.
    Ambiguous,
}

/// Mean resultant length of unit normals below which they do not describe one face (≈ 18°
/// of spread; a right-angled corner gives 0.71).
const MIN_NORMAL_AGREEMENT: f64 = 0.95;

/// How to build a [`SliceMap`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSettings {
    /// ε of eq. 1, metres.
    pub epsilon: f64,
    /// The cell size asked for, metres (coarsened for sparse clouds and huge extents).
    pub resolution: f64,
    /// Empty space kept around the footprint, metres.
    pub margin: f64,
    /// Whether the cloud is the whole object or a partial view.
    pub coverage: Coverage,
    /// In a partial view, gaps in the footprint up to twice this wide are closed (the band a
    /// finger hides), metres.
    pub occlusion_radius: f64,
    /// A disc (centre, radius; plane frame) assumed to be on the object although unseen: the goal
    /// area when P_d = ∅ (section III-D).
    pub assumed_free: Option<(Vector2<f64>, f64)>,
}

impl MapSettings {
    /// The settings Algorithm 3 uses for a cloud of this coverage.
    pub fn for_planner(config: &super::PlannerConfig, coverage: Coverage) -> Self {
        Self {
            epsilon: config.epsilon,
            resolution: config.grid_resolution,
            margin: config.finger_length + 0.02,
            coverage,
            // The finger hides a band of its width plus the robot filter's margins.
            occlusion_radius: config.finger_width + 2.0 * config.grid_resolution,
            assumed_free: None,
        }
    }
}

/// Upper bound on the number of cells of a map; coarser cells are used beyond it.
const MAX_CELLS: usize = 4_000_000;

impl SliceMap {
    /// Bins `cloud` on `plane` as `settings` say.
    pub fn new(cloud: &PointCloud, plane: &SlidingPlane, settings: &MapSettings) -> Self {
        let MapSettings { epsilon, resolution, margin, coverage, occlusion_radius, assumed_free } = *settings;
        let projected: Vec<Vector2<f64>> = cloud.points().iter().map(|p| plane.project(p)).collect();
        let heights: Vec<f64> = cloud.points().iter().map(|p| plane.height(p)).collect();
        let (mut lo, mut hi) = (projected[0], projected[0]);
        for p in &projected {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        lo -= Vector2::repeat(margin);
        hi += Vector2::repeat(margin);
        let extent = hi - lo;
        let mut cell = resolution.max(typical_spacing(cloud) * 1.5);
        while (extent.x / cell).ceil() * (extent.y / cell).ceil() > MAX_CELLS as f64 {
            cell *= 1.5;
        }
        let width = ((extent.x / cell).ceil() as usize).max(1);
        let height = ((extent.y / cell).ceil() as usize).max(1);
        let n = width * height;
        let mut counts = vec![0u32; n + 1];
        let index = |p: &Vector2<f64>| {
            let i = (((p.x - lo.x) / cell) as usize).min(width - 1);
            let j = (((p.y - lo.y) / cell) as usize).min(height - 1);
            j * width + i
        };
        let cells: Vec<usize> = projected.iter().map(index).collect();
        for &c in &cells {
            counts[c + 1] += 1;
        }
        for c in 0..n {
            counts[c + 1] += counts[c];
        }
        let cell_start = counts.clone();
        let mut fill = counts;
        let mut cell_points = vec![0u32; cloud.len()];
        for (i, &c) in cells.iter().enumerate() {
            cell_points[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        let has_data: Vec<bool> = (0..n).map(|c| cell_start[c + 1] > cell_start[c]).collect();
        let mut obstacle = vec![false; n];
        let mut raw_support = vec![false; n];
        for (&c, &h) in cells.iter().zip(&heights) {
            if h < -epsilon {
                obstacle[c] = true;
            } else if h.abs() < epsilon {
                raw_support[c] = true;
            }
        }
        let closed_support = close(&raw_support, width, height, 1);
        // A partial view has gaps where the fingers hide the object: close over them.
        let gap = match coverage {
            Coverage::Full => 1,
            Coverage::Partial => ((occlusion_radius / cell).ceil() as usize).max(1),
        };
        let mut footprint = close(&has_data, width, height, gap);
        if let Some((center, radius)) = assumed_free {
            for (c, cell_in) in footprint.iter_mut().enumerate() {
                let (i, j) = (c % width, c / width);
                let p = lo + Vector2::new((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
                *cell_in |= (p - center).norm() <= radius;
            }
        }
        for (f, &d) in footprint.iter_mut().zip(&has_data) {
            *f |= d;
        }
        let footprint = fill_holes(footprint, width, height);
        let support = (0..n).map(|c| closed_support[c] && !obstacle[c]).collect();
        Self {
            origin: lo,
            cell,
            width,
            height,
            coverage,
            has_data,
            support,
            obstacle,
            footprint,
            cell_start,
            cell_points,
        }
    }

    /// The cell side, metres.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    fn cell_index(&self, p: &Vector2<f64>) -> Option<usize> {
        let fx = (p.x - self.origin.x) / self.cell;
        let fy = (p.y - self.origin.y) / self.cell;
        if !(fx >= 0.0 && fy >= 0.0) || fx >= self.width as f64 || fy >= self.height as f64 {
            return None;
        }
        Some(fy as usize * self.width + fx as usize)
    }

    fn center(&self, index: usize) -> Vector2<f64> {
        let (i, j) = (index % self.width, index / self.width);
        self.origin + Vector2::new((i as f64 + 0.5) * self.cell, (j as f64 + 0.5) * self.cell)
    }

    /// Whether any point projects near `p` (the footprint, closed).
    pub fn in_footprint(&self, p: &Vector2<f64>) -> bool {
        self.cell_index(p).is_some_and(|c| self.footprint[c])
    }

    /// Whether the object stands above the sliding area at `p` (it would hit the finger).
    pub fn is_obstacle(&self, p: &Vector2<f64>) -> bool {
        self.cell_index(p).is_some_and(|c| self.obstacle[c])
    }

    /// The fingertip test of section III-F: the region of P nearest to `p` along z̃ must lie in
    /// P_s. Where the cloud has no data, a full model means "off the object"; a partial view means
    /// "unknown, assumed free" (section III-D) inside the object's footprint, and off the object
    /// outside it.
    pub fn fingertip_admissible(&self, p: &Vector2<f64>) -> bool {
        let Some(c) = self.cell_index(p) else {
            return false;
        };
        let (i, j) = ((c % self.width) as isize, (c / self.width) as isize);
        for (di, dj) in [(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)] {
            let (ni, nj) = (i + di, j + dj);
            if ni >= 0 && nj >= 0 && (ni as usize) < self.width && (nj as usize) < self.height {
                if self.obstacle[nj as usize * self.width + ni as usize] {
                    return false;
                }
            }
        }
        self.support[c] || (!self.has_data[c] && self.footprint[c] && self.coverage == Coverage::Partial)
    }

    /// Centres of obstacle cells within `radius` of `p`.
    pub fn obstacles_near(&self, p: &Vector2<f64>, radius: f64) -> Vec<Vector2<f64>> {
        self.cells_near(p, radius).filter(|&c| self.obstacle[c]).map(|c| self.center(c)).collect()
    }

    fn cells_near(&self, p: &Vector2<f64>, radius: f64) -> impl Iterator<Item = usize> + '_ {
        let to_cell = |v: f64, o: f64, n: usize| (((v - o) / self.cell).floor().max(0.0) as usize).min(n - 1);
        let (i0, i1) = (to_cell(p.x - radius, self.origin.x, self.width), to_cell(p.x + radius, self.origin.x, self.width));
        let (j0, j1) = (to_cell(p.y - radius, self.origin.y, self.height), to_cell(p.y + radius, self.origin.y, self.height));
        let r2 = (radius + self.cell) * (radius + self.cell);
        let p = *p;
        (j0..=j1)
            .flat_map(move |j| (i0..=i1).map(move |i| j * self.width + i))
            .filter(move |&c| (self.center(c) - p).norm_squared() <= r2)
    }

    /// Where the ray from `from` along unit `direction` leaves the footprint: the last footprint
    /// sample before the first gap (samples before the ray first enters the footprint, such as
    /// the occluded region under a fingertip, are skipped).
    pub fn footprint_exit(&self, from: &Vector2<f64>, direction: &Vector2<f64>) -> Option<Vector2<f64>> {
        let step = self.cell * 0.5;
        let max_steps = ((self.width + self.height) * 2) as usize;
        let mut last_inside = None;
        for s in 0..max_steps {
            let p = from + direction * (s as f64 * step);
            match (self.in_footprint(&p), last_inside) {
                (true, _) => last_inside = Some(p),
                (false, Some(inside)) => return Some(inside),
                (false, None) if self.cell_index(&p).is_none() => return None,
                (false, None) => {}
            }
        }
        last_inside
    }

    /// The outward normal of the footprint's border near `at`: perpendicular to the line fitted
    /// to the border cells in a disc of `radius`, pointing away from the footprint cells there.
    /// `None` where the border is not straight (a corner has no normal to push along).
    pub fn border_normal(&self, at: &Vector2<f64>, radius: f64) -> Option<Vector2<f64>> {
        let (mut inward, mut inside, mut total) = (Vector2::zeros(), 0usize, 0usize);
        let mut edge: Vec<Vector2<f64>> = Vec::new();
        for c in self.cells_near(at, radius) {
            total += 1;
            if self.footprint[c] {
                inward += self.center(c) - at;
                inside += 1;
                if self.on_border(c) {
                    edge.push(self.center(c));
                }
            }
        }
        if inside == 0 || inside == total {
            return None;
        }
        let along = line_direction(&edge)?;
        let normal = crate::geometry::perp(&along);
        Some(if normal.dot(&inward) > 0.0 { -normal } else { normal })
    }

    fn on_border(&self, c: usize) -> bool {
        let (i, j) = ((c % self.width) as isize, (c / self.width) as isize);
        let outside = |ni: isize, nj: isize| {
            ni < 0 || nj < 0 || ni as usize >= self.width || nj as usize >= self.height
                || !self.footprint[nj as usize * self.width + ni as usize]
        };
        outside(i + 1, j) || outside(i - 1, j) || outside(i, j + 1) || outside(i, j - 1)
    }

    /// Centres of the footprint's cells that have a neighbour outside it.
    pub fn border_cells(&self) -> Vec<Vector2<f64>> {
        (0..self.footprint.len()).filter(|&c| self.footprint[c] && self.on_border(c)).map(|c| self.center(c)).collect()
    }

    /// The "opposite surface" of section III-E near `at`: the mean in-plane direction of the
    /// normals of points projecting within `radius` whose normals lie mostly in the plane, with
    /// their mean height. `None` when the cloud has no normals or no such surface there.
    pub fn surface_normal_near(
        &self,
        cloud: &PointCloud,
        plane: &SlidingPlane,
        at: &Vector2<f64>,
        radius: f64,
    ) -> Option<SurfaceNear> {
        let normals = cloud.normals()?;
        let (mut sum, mut height, mut count) = (Vector2::zeros(), 0.0, 0usize);
        for c in self.cells_near(at, radius) {
            for &k in &self.cell_points[self.cell_start[c] as usize..self.cell_start[c + 1] as usize] {
                let point = &cloud.points()[k as usize];
                if (plane.project(point) - at).norm() > radius {
                    continue;
                }
                let in_plane = plane.project_direction(&normals[k as usize]);
                if in_plane.norm() >= 0.7 {
                    sum += in_plane.normalize();
                    height += plane.height(point);
                    count += 1;
                }
            }
        }
        if count < 3 {
            return None;
        }
        // Normals that disagree (a corner, an edge between faces) define no face to push.
        if sum.norm() / (count as f64) < MIN_NORMAL_AGREEMENT {
            return Some(SurfaceNear::Ambiguous);
        }
        Some(SurfaceNear::Face { normal: sum.normalize(), height: height / count as f64 })
    }
}

impl SliceMap {
    /// The outward normal at a border point and the height of the surface there: the opposite
    /// surface's normal when the cloud has one (section III-E), otherwise the footprint border's;
    /// `None` at corners and where no border is found.
    pub fn surface_at(
        &self,
        cloud: &PointCloud,
        plane: &SlidingPlane,
        at: &Vector2<f64>,
        radius: f64,
    ) -> Option<(Vector2<f64>, f64)> {
        let border = self.border_normal(at, radius);
        match self.surface_normal_near(cloud, plane, at, radius) {
            Some(SurfaceNear::Face { normal, height }) => match border {
                // Estimated normals may point inwards; the footprint says which way is out.
                Some(b) if normal.dot(&b) < 0.0 => Some((-normal, height)),
                _ => Some((normal, height)),
            },
            Some(SurfaceNear::Ambiguous) => None,
            None => border.map(|b| (b, 0.0)),
        }
    }
}

/// A median nearest-neighbour spacing of the cloud, from a deterministic subset of points.
fn typical_spacing(cloud: &PointCloud) -> f64 {
    let (lo, hi) = cloud.bounds();
    let diagonal = (hi - lo).norm().max(1e-6);
    let grid = crate::cloud::SpatialGrid::new(cloud.points(), diagonal / 64.0);
    let stride = (cloud.len() / 200).max(1);
    let mut spacings: Vec<f64> = (0..cloud.len())
        .step_by(stride)
        .filter_map(|i| {
            let near = grid.k_nearest_within(&cloud.points()[i], 2, diagonal / 64.0);
            near.get(1).map(|&(_, d2)| d2.sqrt())
        })
        .collect();
    if spacings.is_empty() {
        return 0.0;
    }
    let mid = spacings.len() / 2;
    *spacings.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The direction of the line through `points` (principal axis), or `None` when they do not lie
/// along a line (the smaller principal variance is not small against the larger).
fn line_direction(points: &[Vector2<f64>]) -> Option<Vector2<f64>> {
    if points.len() < 2 {
        return None;
    }
    let mean = points.iter().sum::<Vector2<f64>>() / points.len() as f64;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let d = p - mean;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    let half_trace = (sxx + syy) / 2.0;
    let spread = (((sxx - syy) / 2.0).powi(2) + sxy * sxy).sqrt();
    let (large, small) = (half_trace + spread, half_trace - spread);
    if large <= 0.0 || small > 0.1 * large {
        return None;
    }
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    Some(Vector2::new(angle.cos(), angle.sin()))
}

/// The footprint with its holes filled: cells that cannot be reached from the map's edge without
/// crossing the footprint are unseen parts of the object (an occlusion in a partial view), not
/// outside it, so no push is planned at their rim.
fn fill_holes(mut footprint: Vec<bool>, width: usize, height: usize) -> Vec<bool> {
    let mut outside = vec![false; footprint.len()];
    let mut stack: Vec<usize> = (0..width)
        .flat_map(|i| [i, (height - 1) * width + i])
        .chain((0..height).flat_map(|j| [j * width, j * width + width - 1]))
        .filter(|&c| !footprint[c])
        .collect();
    while let Some(c) = stack.pop() {
        if outside[c] || footprint[c] {
            continue;
        }
        outside[c] = true;
        let (i, j) = (c % width, c / width);
        if i > 0 { stack.push(c - 1); }
        if i + 1 < width { stack.push(c + 1); }
        if j > 0 { stack.push(c - width); }
        if j + 1 < height { stack.push(c + width); }
    }
    for (cell, out) in footprint.iter_mut().zip(outside) {
        *cell = !out;
    }
    footprint
}

/// Morphological closing (dilation, then erosion) of a boolean grid with a square of half-size
/// `radius` cells, by running sums along rows and then columns.
fn close(cells: &[bool], width: usize, height: usize, radius: usize) -> Vec<bool> {
    let dilated = square_filter(cells, width, height, radius, false);
    square_filter(&dilated, width, height, radius, true)
}

/// `erode = false`: a cell is set when any cell of its square is; `erode = true`: when all are
/// (cells beyond the grid count as unset).
fn square_filter(cells: &[bool], width: usize, height: usize, radius: usize, erode: bool) -> Vec<bool> {
    let pass = |input: &[bool], len: usize, count: usize, at: &dyn Fn(usize, usize) -> usize| -> Vec<bool> {
        let mut out = vec![false; input.len()];
        let mut prefix = vec![0u32; len + 1];
        for line in 0..count {
            for k in 0..len {
                prefix[k + 1] = prefix[k] + input[at(line, k)] as u32;
            }
            for k in 0..len {
                let (a, b) = (k.saturating_sub(radius), (k + radius + 1).min(len));
                let set = prefix[b] - prefix[a];
                out[at(line, k)] = if erode { set as usize == 2 * radius + 1 } else { set > 0 };
            }
        }
        out
    };
    let rows = pass(cells, width, height, &|j, i| j * width + i);
    pass(&rows, height, width, &|i, j| j * width + i)
}
