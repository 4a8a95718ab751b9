//! The planner's index of an object model for one closing axis z̃: everything of eq. 1 and
//! section III-E that does not depend on where the fingertip is, built once and kept between
//! plans.
//!
//! Points are expressed in the axis's *canonical* plane coordinates: u, v along the sliding-plane
//! axes (which depend only on z̃, DESIGN conventions) measured from the object's origin, and the
//! height h = z̃ᵀp̃. A plan at contact p̃0 reads them shifted by (u, v, h) of p̃0, so one index
//! serves every contact on the same axis. Cells are anchored at multiples of the cell size, so
//! an index built from any cloud bins the same point into the same cell, and each cell keeps its
//! points sorted: results never depend on the order the points came in, which is what makes an
//! [`SliceIndex::apply`] update equal to a fresh build.
//!
//! Per cell the index keeps the points, their lowest height (the obstacle test of a slice), the
//! footprint (any point projects there; closed over sampling gaps and, in a partial view, over
//! the band a finger hides; holes filled), and, on the footprint's border, the surface a pusher
//! would push: the outward in-plane normal and the height of the face (section III-E's "opposite
//! surface" when the cloud has normals there, otherwise the visible border's line).

use super::grid::{border_cells, close, dilate, fill_holes, CellGrid, CellRect};
use super::surface::BorderSurface;
use super::Coverage;
use crate::cloud::PointCloud;
use crate::geometry::SlidingPlane;
use nalgebra::{Point3, Vector2, Vector3};

/// A model point in canonical plane coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct IndexedPoint {
    /// (u, v), metres.
    pub uv: Vector2<f64>,
    /// h = z̃ᵀp̃, metres.
    pub height: f64,
    /// The direction of the unit normal's projection on the plane, when the cloud has a normal
    /// there that lies near the plane (projection ≥ 0.7): a side face a pusher could push.
    pub side_normal: Option<Vector2<f64>>,
}

impl IndexedPoint {
    /// The record of object-frame point `p` with normal `normal` in the frame of the index.
    fn new(frame: &SlidingPlane, p: &Point3<f64>, normal: Option<&Vector3<f64>>) -> Self {
        let side_normal = normal.map(|n| frame.project_direction(n)).filter(|n| n.norm() >= 0.7).map(|n| n.normalize());
        Self { uv: frame.project(p), height: frame.height(p), side_normal }
    }
}

/// How an index is built (from the planner's configuration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct IndexSettings {
    /// The cell size asked for, metres (coarsened for sparse clouds and huge extents).
    pub resolution: f64,
    /// Empty space kept around the data, metres (at least [`RING_CELLS`] cells).
    pub margin: f64,
    /// Whether the cloud is the whole object or a partial view.
    pub coverage: Coverage,
    /// In a partial view, footprint gaps up to twice this wide are closed, metres (only a depth
    /// edge's unknown strip when the caller knows what was observed: unseen space is then told
    /// apart from free space, not guessed from gaps).
    pub occlusion_radius: f64,
}

impl IndexSettings {
    /// The margin with cells of side `cell`.
    fn margin_for(&self, cell: f64) -> f64 {
        self.margin.max(RING_CELLS * cell)
    }

    pub(super) fn for_planner(config: &super::PlannerConfig, coverage: Coverage, space_observed: bool) -> Self {
        Self {
            resolution: config.grid_resolution,
            // A whole model has nothing beyond its data: a ring of cells around it is enough. A
            // partial view keeps the finger's reach and more around it, where the plane may be
            // unseen (its cells memoise what the camera saw there).
            margin: match coverage {
                Coverage::Full => 0.0,
                Coverage::Partial => config.finger_length + 0.02,
            },
            coverage,
            // The finger hides a band of its width plus the robot filter's margins.
            // With the observed space known, only the thin unknown strip a depth edge leaves is
            // closed (the outline stays straight where the view's samples are ragged).
            occlusion_radius: if space_observed { super::observed::EDGE_GAP } else { config.finger_width + 2.0 * config.grid_resolution },
        }
    }
}

/// Empty cells kept around the data at least: the closing of a whole model (one cell) and the
/// hole filling (from outside the footprint) see the same as on an unbounded grid.
const RING_CELLS: f64 = 3.0;

/// Upper bound on the number of cells of an index; coarser cells are used beyond it.
const MAX_CELLS: usize = 4_000_000;

/// Grids are extended in blocks of this many cells, so that small growth does not reallocate.
const GROWTH_BLOCK: i64 = 16;

/// The kept index (module docs).
#[derive(Debug, Clone)]
pub(super) struct SliceIndex {
    axis: Vector3<f64>,
    axes: (Vector3<f64>, Vector3<f64>),
    settings: IndexSettings,
    grid: CellGrid,
    /// Every point, cell after cell in cell order, each cell's sorted canonically: cell c holds
    /// `points[starts[c]..starts[c + 1]]`. One array, not one per cell: a partial view's grid
    /// is mostly empty margin.
    points: Vec<IndexedPoint>,
    starts: Vec<usize>,
    min_height: Vec<f64>,
    has_data: Vec<bool>,
    footprint: Vec<bool>,
    /// Footprint cells with one of their four edge neighbours outside it (the border line).
    border4: Vec<bool>,
    /// Footprint cells with one of their eight neighbours outside it (a ray leaving the
    /// footprint diagonally exits from such a cell).
    border8: Vec<bool>,
    /// The surfaces of the `border8` cells that have one, in cell order.
    surfaces: Vec<(usize, BorderSurface)>,
    /// Cells of the border line (a four-neighbour outside the footprint) with a surface, in cell
    /// order: the push points of rotations and the candidate directions of translations.
    border: Vec<usize>,
    normal_radius: f64,
}

impl SliceIndex {
    /// Indexes `cloud` for the closing axis `axis` (unit) with cells of `cell` metres.
    pub(super) fn build(cloud: &PointCloud, axis: &Vector3<f64>, cell: f64, settings: IndexSettings) -> Self {
        let frame = SlidingPlane::new(Point3::origin(), axis).expect("the planner validated the closing axis");
        let axes = frame.axes();
        let records: Vec<IndexedPoint> = indexed_points(cloud, &frame);
        let (lo, hi) = bounds(&records);
        let mut cell = cell;
        while ((hi - lo).x / cell + 2.0 * settings.margin_for(cell) / cell) * ((hi - lo).y / cell + 2.0 * settings.margin_for(cell) / cell)
            > MAX_CELLS as f64
        {
            cell *= 1.5;
        }
        let grid = CellGrid::covering(lo, hi, cell, settings.margin_for(cell), GROWTH_BLOCK);
        let cells: Vec<usize> = records.iter().map(|r| grid.index_of(&r.uv).expect("the grid covers every point")).collect();
        let (points, starts) = bin(records, &cells, grid.len());
        let mut index = Self {
            axis: *axis,
            axes,
            settings,
            points,
            starts,
            min_height: vec![f64::INFINITY; grid.len()],
            has_data: vec![false; grid.len()],
            footprint: Vec::new(),
            border4: Vec::new(),
            border8: Vec::new(),
            surfaces: Vec::new(),
            border: Vec::new(),
            normal_radius: (3.0 * grid.cell()).max(0.006),
            grid,
        };
        index.refresh_cells(&index.data_cells());
        index.refresh_footprint(None);
        index
    }

    /// The closing axis this index is for.
    pub(super) fn axis(&self) -> &Vector3<f64> {
        &self.axis
    }

    /// The cell side, metres.
    pub(super) fn cell_size(&self) -> f64 {
        self.grid.cell()
    }

    /// The settings it was built with.
    pub(super) fn settings(&self) -> &IndexSettings {
        &self.settings
    }

    /// (u, v, h) of an object-frame point.
    pub(super) fn canonical(&self, p: &Point3<f64>) -> (Vector2<f64>, f64) {
        (Vector2::new(self.axes.0.dot(&p.coords), self.axes.1.dot(&p.coords)), self.axis.dot(&p.coords))
    }

    /// The object-frame point at canonical (u, v) and height h.
    pub(super) fn object_point(&self, uv: &Vector2<f64>, height: f64) -> Point3<f64> {
        Point3::from(self.axes.0 * uv.x + self.axes.1 * uv.y + self.axis * height)
    }

    /// Updates the index for points taken out of the model and points put in (a fused view:
    /// voxels whose average moved are one of each). Only the cells they touch, and the border
    /// surfaces within reach of a change, are recomputed; unless the view reaches beyond the grid,
    /// which then grows (the answer is whether it did).
    pub(super) fn apply(&mut self, removed: &[(Point3<f64>, Option<Vector3<f64>>)], added: &[(Point3<f64>, Option<Vector3<f64>>)]) -> bool {
        let frame = SlidingPlane::new(Point3::origin(), &self.axis).expect("the index's axis is valid");
        let to_record = |(p, n): &(Point3<f64>, Option<Vector3<f64>>)| IndexedPoint::new(&frame, p, n.as_ref());
        let added: Vec<IndexedPoint> = added.iter().map(to_record).collect();
        let margin = self.settings.margin_for(self.grid.cell());
        let grown = (!added.is_empty()).then(|| bounds(&added)).and_then(|(lo, hi)| self.grid.grown_to(lo, hi, margin, GROWTH_BLOCK));
        let regridded = grown.is_some();
        if let Some(grown) = grown {
            self.regrid(grown);
        }
        // The positions (in `points`) of the removed points: the first equal point of their cell
        // not already taken out.
        let mut taken = vec![false; self.points.len()];
        let mut dirty = Vec::new();
        for record in removed.iter().map(to_record) {
            let Some(c) = self.grid.index_of(&record.uv) else { continue };
            if let Some(k) = (self.starts[c]..self.starts[c + 1]).find(|&k| !taken[k] && self.points[k] == record) {
                taken[k] = true;
                dirty.push(c);
            }
        }
        let cells: Vec<usize> = added.iter().map(|record| self.grid.index_of(&record.uv).expect("the grid was grown to cover every point")).collect();
        dirty.extend(&cells);
        dirty.sort_unstable();
        dirty.dedup();
        // The new points by cell (their order within a cell does not matter: a dirty cell's
        // points are sorted again below).
        let (put, put_starts) = bin(added, &cells, self.grid.len());
        // The points again, cell after cell: the kept ones, then the new ones of the cell.
        let mut points = Vec::with_capacity(self.points.len() + put.len());
        let mut starts = Vec::with_capacity(self.starts.len());
        for c in 0..self.grid.len() {
            starts.push(points.len());
            points.extend((self.starts[c]..self.starts[c + 1]).filter(|&k| !taken[k]).map(|k| self.points[k]));
            points.extend_from_slice(&put[put_starts[c]..put_starts[c + 1]]);
        }
        starts.push(points.len());
        (self.points, self.starts) = (points, starts);
        self.refresh_cells(&dirty);
        // On a new grid every footprint cell and surface is computed again, as a build would.
        self.refresh_footprint((!regridded).then_some(&dirty[..]));
        regridded
    }

    /// Moves the points' cells and their lowest heights onto a larger grid (same anchoring); the
    /// footprint and the surfaces are left to be computed again. The points keep their order: the
    /// old grid's cells lie in the new one in the same row-major order.
    fn regrid(&mut self, grown: CellGrid) {
        let old = std::mem::replace(&mut self.grid, grown);
        let n = self.grid.len();
        let mut starts = vec![0usize; n + 1];
        let (mut min_height, mut has_data) = (vec![f64::INFINITY; n], vec![false; n]);
        for c in 0..old.len() {
            let moved = self.grid.remap(&old, c);
            starts[moved + 1] = self.starts[c + 1] - self.starts[c];
            (min_height[moved], has_data[moved]) = (self.min_height[c], self.has_data[c]);
        }
        for c in 0..n {
            starts[c + 1] += starts[c];
        }
        (self.starts, self.min_height, self.has_data) = (starts, min_height, has_data);
    }

    /// The cells with points, in cell order.
    fn data_cells(&self) -> Vec<usize> {
        (0..self.grid.len()).filter(|&c| self.starts[c + 1] > self.starts[c]).collect()
    }

    /// Sorts the points of `cells` canonically and recomputes their lowest height and data flag.
    fn refresh_cells(&mut self, cells: &[usize]) {
        for &c in cells {
            let list = &mut self.points[self.starts[c]..self.starts[c + 1]];
            // A total order on everything a point holds: equal points are interchangeable, so
            // the order never depends on the order the points came in.
            // The later keys are compared only on ties (`then_with`): sorting is a tenth of a build.
            list.sort_unstable_by(|a, b| {
                a.height.total_cmp(&b.height).then_with(|| {
                    let normal = |p: &IndexedPoint| p.side_normal.map_or([f64::NAN; 2], |n| [n.x, n.y]);
                    let (na, nb) = (normal(a), normal(b));
                    a.uv.x
                        .total_cmp(&b.uv.x)
                        .then(a.uv.y.total_cmp(&b.uv.y))
                        .then(na[0].total_cmp(&nb[0]))
                        .then(na[1].total_cmp(&nb[1]))
                })
            });
            self.min_height[c] = list.first().map_or(f64::INFINITY, |p| p.height);
            self.has_data[c] = !list.is_empty();
        }
    }

    /// Recomputes the footprint, then the border surfaces: all of them, or (after an update) those
    /// within the normal radius of a changed cell or of a cell whose footprint changed.
    fn refresh_footprint(&mut self, changed: Option<&[usize]>) {
        let (width, height) = (self.grid.width(), self.grid.height());
        let gap = match self.settings.coverage {
            Coverage::Full => 1,
            Coverage::Partial => ((self.settings.occlusion_radius / self.grid.cell()).ceil() as usize).max(1),
        };
        // The closing of the data lies within the data's bounding block, so the closing, the
        // hole filling and the border run on that block grown by the closing's reach and one
        // empty ring (which joins the outside beyond the block): the same as on the whole grid.
        let mut footprint = vec![false; self.grid.len()];
        let (mut border4, mut border8) = (vec![false; self.grid.len()], vec![false; self.grid.len()]);
        if let Some(data) = CellRect::bounding(&self.has_data, width) {
            let block = data.grown(gap + 1, width, height);
            let (block_width, block_height) = (block.width(), block.height());
            let has_data = block.extract(&self.has_data, width);
            let mut closed = close(&has_data, block_width, block_height, gap);
            for (f, &d) in closed.iter_mut().zip(&has_data) {
                *f |= d;
            }
            let filled = fill_holes(closed, block_width, block_height);
            let (four, eight) = border_cells(&filled, block_width, block_height);
            block.insert(&filled, &mut footprint, width);
            block.insert(&four, &mut border4, width);
            block.insert(&eight, &mut border8, width);
        }
        let to_refresh: Vec<usize> = match changed {
            None => (0..self.grid.len()).filter(|&c| border8[c]).collect(),
            Some(changed) => {
                let mut seeds: Vec<bool> = footprint.iter().zip(&self.footprint).map(|(new, old)| new != old).collect();
                for &c in changed {
                    seeds[c] = true;
                }
                // Every cell within reach of a seed, and a few more: the square around the disc
                // (recomputing a surface that did not change gives it again).
                let reach = ((self.normal_radius / self.grid.cell()).ceil() as usize) + 3;
                match CellRect::bounding(&seeds, width) {
                    None => Vec::new(),
                    Some(seeded) => {
                        let block = seeded.grown(reach, width, height);
                        let marked = dilate(&block.extract(&seeds, width), block.width(), block.height(), reach);
                        block.cells(width).zip(marked).filter_map(|(c, marked)| marked.then_some(c)).collect()
                    }
                }
            }
        };
        self.footprint = footprint;
        self.border4 = border4;
        self.border8 = border8;
        let recomputed: Vec<(usize, BorderSurface)> = to_refresh
            .iter()
            .filter(|&&c| self.border8[c])
            .filter_map(|&c| self.surface_near(&self.grid.center(c)).map(|surface| (c, surface)))
            .collect();
        // The kept surfaces of the cells not recomputed, and the recomputed ones, in cell order
        // (both lists are).
        let kept = match changed {
            None => Vec::new(),
            Some(_) => std::mem::take(&mut self.surfaces).into_iter().filter(|(c, _)| to_refresh.binary_search(c).is_err()).collect(),
        };
        self.surfaces = merge_by_cell(kept, recomputed);
        self.border = self.surfaces.iter().map(|&(c, _)| c).filter(|&c| self.border4[c]).collect();
    }

    /// The grid.
    pub(super) fn grid(&self) -> &CellGrid {
        &self.grid
    }

    /// The points of a cell, sorted by height.
    pub(super) fn points_in(&self, c: usize) -> &[IndexedPoint] {
        &self.points[self.starts[c]..self.starts[c + 1]]
    }

    /// The lowest height in a cell (∞ when empty).
    pub(super) fn min_height(&self, c: usize) -> f64 {
        self.min_height[c]
    }

    /// The lowest canonical height of each cell, row-major.
    pub(super) fn min_heights(&self) -> &[f64] {
        &self.min_height
    }

    /// Whether any point projects into a cell.
    pub(super) fn has_data(&self, c: usize) -> bool {
        self.has_data[c]
    }

    /// Whether a cell is in the footprint.
    pub(super) fn in_footprint(&self, c: usize) -> bool {
        self.footprint[c]
    }

    /// The surface at a cell next to the outside (eight-neighbourhood: a ray leaving the
    /// footprint diagonally exits from such a cell).
    pub(super) fn surface(&self, c: usize) -> Option<BorderSurface> {
        if !self.border8[c] {
            return None;
        }
        self.surfaces.binary_search_by_key(&c, |&(at, _)| at).ok().map(|k| self.surfaces[k].1)
    }

    /// Whether a footprint cell has one of its four edge neighbours outside the footprint.
    pub(super) fn on_border_line(&self, c: usize) -> bool {
        self.border4[c]
    }

    /// The radius over which the surfaces' normals are read, metres.
    pub(super) fn normal_radius(&self) -> f64 {
        self.normal_radius
    }

    /// The border cells with a surface, in cell order.
    pub(super) fn border(&self) -> &[usize] {
        &self.border
    }

    /// The points within `radius` of the canonical point (uv, h), with their squared distance.
    pub(super) fn points_within(&self, uv: &Vector2<f64>, height: f64, radius: f64) -> impl Iterator<Item = f64> + '_ {
        let (uv, r2) = (*uv, radius * radius);
        self.grid
            .cells_near(uv, radius)
            .flat_map(move |c| self.points_in(c).iter())
            .map(move |p| (p.uv - uv).norm_squared() + (p.height - height).powi(2))
            .filter(move |d2| *d2 <= r2)
    }
}

fn indexed_points(cloud: &PointCloud, frame: &SlidingPlane) -> Vec<IndexedPoint> {
    let normals = cloud.normals();
    cloud
        .points()
        .iter()
        .enumerate()
        .map(|(i, p)| IndexedPoint::new(frame, p, normals.map(|n| &n[i])))
        .collect()
}

/// The records sorted by cell (a counting sort, stable), and where each cell's run starts
/// (`cell_count + 1` entries).
fn bin(records: Vec<IndexedPoint>, cells: &[usize], cell_count: usize) -> (Vec<IndexedPoint>, Vec<usize>) {
    let mut starts = vec![0usize; cell_count + 1];
    for &c in cells {
        starts[c + 1] += 1;
    }
    for c in 0..cell_count {
        starts[c + 1] += starts[c];
    }
    let mut next = starts.clone();
    let mut sorted = records.clone();
    for (record, &c) in records.into_iter().zip(cells) {
        sorted[next[c]] = record;
        next[c] += 1;
    }
    (sorted, starts)
}

/// Two lists of cells' surfaces, each in cell order and with no cell in both, as one.
fn merge_by_cell(a: Vec<(usize, BorderSurface)>, b: Vec<(usize, BorderSurface)>) -> Vec<(usize, BorderSurface)> {
    let mut merged = Vec::with_capacity(a.len() + b.len());
    let (mut a, mut b) = (a.into_iter().peekable(), b.into_iter().peekable());
    loop {
        let next = match (a.peek(), b.peek()) {
            (Some(x), Some(y)) => if x.0 < y.0 { a.next() } else { b.next() },
            (Some(_), None) => a.next(),
            (None, _) => b.next(),
        };
        match next {
            Some(entry) => merged.push(entry),
            None => return merged,
        }
    }
}

fn bounds(records: &[IndexedPoint]) -> (Vector2<f64>, Vector2<f64>) {
    let first = records.first().map_or(Vector2::zeros(), |r| r.uv);
    records.iter().fold((first, first), |(lo, hi), r| (lo.inf(&r.uv), hi.sup(&r.uv)))
}
