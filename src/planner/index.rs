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

use super::cell_normals::CellNormals;
use super::grid::{border_cells, close, dilate, fill_holes, CellGrid, CellRect, LineFit};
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

/// The face a pusher meets at a border cell: outward unit normal (plane axes) and the mean
/// canonical height of the face's points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct BorderSurface {
    pub normal: Vector2<f64>,
    /// `None` when the face is only known from the footprint (no normals there): the pusher
    /// pushes at the contact's height.
    pub height: Option<f64>,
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

/// Mean resultant length of unit normals below which they do not describe one face (≈ 18° of
/// spread; a right-angled corner gives 0.71).
const MIN_NORMAL_AGREEMENT: f64 = 0.95;

/// The same over the fine radius, where a rounded end of 5 mm radius (the YCB spatula's handle)
/// spreads its normals by ±0.6 rad (0.94) and a right-angled corner still gives 0.71. A chosen
/// figure: an edge of 135° or more (0.92) counts as one face at that scale.
const MIN_CURVED_AGREEMENT: f64 = 0.9;

/// What the normals near a border point say.
enum FaceFit {
    /// Fewer than three points with in-plane normals.
    TooFew,
    /// Their mean resultant length is below the agreement asked for.
    Disagree,
    /// One face: mean unit normal (not yet oriented) and mean canonical height.
    Face { normal: Vector2<f64>, height: f64 },
}

/// Grids are extended in blocks of this many cells, so that small growth does not reallocate.
const GROWTH_BLOCK: i64 = 16;

/// The kept index (module docs).
#[derive(Debug, Clone)]
pub(super) struct SliceIndex {
    axis: Vector3<f64>,
    axes: (Vector3<f64>, Vector3<f64>),
    settings: IndexSettings,
    grid: CellGrid,
    points: Vec<Vec<IndexedPoint>>,
    min_height: Vec<f64>,
    normals: Vec<CellNormals>,
    has_data: Vec<bool>,
    footprint: Vec<bool>,
    /// Footprint cells with one of their four edge neighbours outside it (the border line).
    border4: Vec<bool>,
    /// Footprint cells with one of their eight neighbours outside it (a ray leaving the
    /// footprint diagonally exits from such a cell).
    border8: Vec<bool>,
    surfaces: Vec<Option<BorderSurface>>,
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
        let mut index = Self {
            axis: *axis,
            axes,
            settings,
            points: vec![Vec::new(); grid.len()],
            min_height: vec![f64::INFINITY; grid.len()],
            normals: vec![CellNormals::default(); grid.len()],
            has_data: vec![false; grid.len()],
            footprint: vec![false; grid.len()],
            border4: vec![false; grid.len()],
            border8: vec![false; grid.len()],
            surfaces: vec![None; grid.len()],
            border: Vec::new(),
            normal_radius: (3.0 * grid.cell()).max(0.006),
            grid,
        };
        let cells: Vec<usize> = records.iter().map(|r| index.grid.index_of(&r.uv).expect("the grid covers every point")).collect();
        let mut counts = vec![0usize; index.grid.len()];
        for &c in &cells {
            counts[c] += 1;
        }
        for (points, &count) in index.points.iter_mut().zip(&counts) {
            points.reserve_exact(count);
        }
        for (record, c) in records.into_iter().zip(cells) {
            index.points[c].push(record);
        }
        let all: Vec<usize> = (0..index.grid.len()).collect();
        index.refresh_cells(&all);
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
    /// surfaces within reach of a change, are recomputed.
    pub(super) fn apply(&mut self, removed: &[(Point3<f64>, Option<Vector3<f64>>)], added: &[(Point3<f64>, Option<Vector3<f64>>)]) {
        let frame = SlidingPlane::new(Point3::origin(), &self.axis).expect("the index's axis is valid");
        let to_record = |(p, n): &(Point3<f64>, Option<Vector3<f64>>)| IndexedPoint::new(&frame, p, n.as_ref());
        let added: Vec<IndexedPoint> = added.iter().map(to_record).collect();
        if !added.is_empty() {
            let (lo, hi) = bounds(&added);
            if let Some(grown) = self.grid.grown_to(lo, hi, self.settings.margin_for(self.grid.cell()), GROWTH_BLOCK) {
                self.regrid(grown);
            }
        }
        let mut dirty = Vec::new();
        for record in removed.iter().map(to_record) {
            let Some(c) = self.grid.index_of(&record.uv) else { continue };
            if let Some(k) = self.points[c].iter().position(|p| *p == record) {
                self.points[c].remove(k);
                dirty.push(c);
            }
        }
        for record in added {
            let c = self.grid.index_of(&record.uv).expect("the grid was grown to cover every point");
            self.points[c].push(record);
            dirty.push(c);
        }
        dirty.sort_unstable();
        dirty.dedup();
        self.refresh_cells(&dirty);
        self.refresh_footprint(Some(&dirty));
    }

    /// Moves every per-cell array onto a larger grid (same anchoring).
    fn regrid(&mut self, grown: CellGrid) {
        let old = std::mem::replace(&mut self.grid, grown);
        let n = self.grid.len();
        let mut points = vec![Vec::new(); n];
        for (c, cell_points) in std::mem::take(&mut self.points).into_iter().enumerate() {
            points[self.grid.remap(&old, c)] = cell_points;
        }
        self.points = points;
        self.min_height = vec![f64::INFINITY; n];
        self.normals = vec![CellNormals::default(); n];
        self.has_data = vec![false; n];
        self.footprint = vec![false; n];
        self.border4 = vec![false; n];
        self.border8 = vec![false; n];
        self.surfaces = vec![None; n];
        let all: Vec<usize> = (0..n).collect();
        self.refresh_cells(&all);
        self.refresh_footprint(None);
    }

    /// Sorts the points of `cells` canonically and recomputes their lowest height and data flag.
    fn refresh_cells(&mut self, cells: &[usize]) {
        for &c in cells {
            let list = &mut self.points[c];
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
            self.normals[c] = CellNormals::of(list);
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
            None => {
                // Cleared in place: every cell is recomputed or stays without a surface.
                self.surfaces.fill(None);
                (0..self.grid.len()).filter(|&c| border8[c]).collect()
            }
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
        for c in to_refresh {
            self.surfaces[c] = if self.border8[c] { self.surface_near(&self.grid.center(c)) } else { None };
        }
        self.border = (0..self.grid.len()).filter(|&c| self.surfaces[c].is_some() && self.border4[c]).collect();
    }

    /// The surface a pusher meets near `at` (canonical): the opposite surface's normal when the
    /// cloud has one (points with in-plane normals), oriented outwards by the footprint,
    /// otherwise the footprint border's; `None` at corners and where no border is found. Normals
    /// that disagree over the normal radius are read again over half of it, so a rounded end (a
    /// handle's) keeps its face while a corner, which disagrees at any radius, has none.
    fn surface_near(&self, at: &Vector2<f64>) -> Option<BorderSurface> {
        let border = self.border_normal(at);
        let fine = (0.5 * self.normal_radius).max(1.5 * self.grid.cell());
        let face = match self.face_normal(at, self.normal_radius, MIN_NORMAL_AGREEMENT) {
            FaceFit::Disagree if fine < self.normal_radius => self.face_normal(at, fine, MIN_CURVED_AGREEMENT),
            fit => fit,
        };
        match face {
            FaceFit::TooFew => border.map(|normal| BorderSurface { normal, height: None }),
            FaceFit::Disagree => None,
            // Estimated normals may point inwards; the footprint says which way is out.
            FaceFit::Face { normal, height } => {
                let normal = match border {
                    Some(b) if normal.dot(&b) < 0.0 => -normal,
                    _ => normal,
                };
                Some(BorderSurface { normal, height: Some(height) })
            }
        }
    }

    /// The mean in-plane normal and height of the points with normals within `radius` of `at`.
    fn face_normal(&self, at: &Vector2<f64>, radius: f64, min_agreement: f64) -> FaceFit {
        let half = self.grid.cell() / 2.0;
        // A cell whose farthest corner is within the radius contributes all its points: its sums.
        let inside = (radius * radius) * (1.0 - 1e-12);
        let mut total = CellNormals::default();
        for (c, centre) in self.grid.cells_near_centred(*at, radius) {
            let sums = &self.normals[c];
            let off = (centre - at).abs();
            // Cells without side normals, or wholly beyond the radius, add nothing.
            if sums.count == 0 || (off.add_scalar(-half)).sup(&Vector2::zeros()).norm_squared() > radius * radius {
                continue;
            }
            if off.add_scalar(half).norm_squared() < inside {
                total.merge(sums);
                continue;
            }
            for point in self.points[c].iter().filter(|p| (p.uv - at).norm_squared() <= radius * radius) {
                total.add(point);
            }
        }
        let CellNormals { sum, height, count } = total;
        if count < 3 {
            FaceFit::TooFew
        } else if sum.norm() / (count as f64) < min_agreement {
            // Normals that disagree (a corner, an edge between faces) define no face to push.
            FaceFit::Disagree
        } else {
            FaceFit::Face { normal: sum.normalize(), height: height / count as f64 }
        }
    }

    /// The outward normal of the footprint's border near `at`: perpendicular to the line fitted to
    /// the border cells in the normal radius, pointing away from the footprint cells there; `None`
    /// where the border is not straight.
    fn border_normal(&self, at: &Vector2<f64>) -> Option<Vector2<f64>> {
        let (mut inward, mut inside, mut total) = (Vector2::zeros(), 0usize, 0usize);
        let mut edge = LineFit::default();
        for (c, centre) in self.grid.cells_near_centred(*at, self.normal_radius) {
            total += 1;
            if self.footprint[c] {
                inward += centre - at;
                inside += 1;
                if self.border4[c] {
                    edge.add(&(centre - at));
                }
            }
        }
        if inside == 0 || inside == total {
            return None;
        }
        let along = edge.direction()?;
        let normal = crate::geometry::perp(&along);
        Some(if normal.dot(&inward) > 0.0 { -normal } else { normal })
    }

    /// The grid.
    pub(super) fn grid(&self) -> &CellGrid {
        &self.grid
    }

    /// The points of a cell, sorted by height.
    pub(super) fn points_in(&self, c: usize) -> &[IndexedPoint] {
        &self.points[c]
    }

    /// The lowest height in a cell (∞ when empty).
    pub(super) fn min_height(&self, c: usize) -> f64 {
        self.min_height[c]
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
        self.surfaces[c]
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
            .flat_map(move |c| self.points[c].iter())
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

fn bounds(records: &[IndexedPoint]) -> (Vector2<f64>, Vector2<f64>) {
    let first = records.first().map_or(Vector2::zeros(), |r| r.uv);
    records.iter().fold((first, first), |(lo, hi), r| (lo.inf(&r.uv), hi.sup(&r.uv)))
}
