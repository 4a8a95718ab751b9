//! A dense, cell-ordered voxel index over a registration target: the nearest-neighbour structure
//! of [`super::icp`].
//!
//! The object model is small (tens of centimetres), so its bounding box fits a dense array of
//! cells: a cell lookup is one multiply-add instead of a hash, and the points (with their normals)
//! are stored sorted by cell, so a query reads contiguous memory. Queries are bounded by the
//! correspondence distance and visit cells in shells of growing Chebyshev distance, skipping cells
//! whose box is farther than the best match so far; near convergence a query reads its own cell and
//! a few neighbours. Measured against [`crate::cloud::SpatialGrid`] (hashed cells) in
//! `benches/perception.rs`.

use crate::{Error, Result};
use nalgebra::{Point3, Vector3};

/// Largest number of cells the dense array may have; a larger box gets coarser cells.
const MAX_CELLS: usize = 1 << 23;

/// One indexed target point with its unit normal, stored in cell order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndexedPoint {
    /// The point, the index's frame.
    pub point: Point3<f64>,
    /// Its unit normal.
    pub normal: Vector3<f64>,
}

/// Dense voxel index over points with normals (see the module docs).
#[derive(Debug, Clone)]
pub struct VoxelIndex {
    origin: Point3<f64>,
    cell_size: f64,
    dims: [usize; 3],
    /// CSR offsets: the points of cell `c` are `points[starts[c]..starts[c + 1]]`.
    starts: Vec<u32>,
    points: Vec<IndexedPoint>,
}

impl VoxelIndex {
    /// Indexes `points` with their `normals` in cubic cells of side `cell_size` (grown when the
    /// bounding box would need more than 2²³ cells).
    pub fn new(points: &[Point3<f64>], normals: &[Vector3<f64>], cell_size: f64) -> Result<Self> {
        if points.is_empty() || points.len() != normals.len() || points.len() >= u32::MAX as usize {
            return Err(Error::InvalidCloud(format!(
                "a voxel index needs as many normals as points (got {} and {})",
                points.len(),
                normals.len()
            )));
        }
        if !(cell_size.is_finite() && cell_size > 0.0) {
            return Err(Error::InvalidConfig(format!("voxel index cell size {cell_size} must be positive")));
        }
        let mut lo = points[0];
        let mut hi = points[0];
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let mut cell_size = cell_size;
        let dims = loop {
            let dims = [0, 1, 2].map(|a| ((hi[a] - lo[a]) / cell_size).floor() as usize + 1);
            if dims.iter().product::<usize>() <= MAX_CELLS {
                break dims;
            }
            cell_size *= 1.5;
        };
        let cell_count = dims[0] * dims[1] * dims[2];
        let cell_of = |p: &Point3<f64>| {
            let c = [0, 1, 2].map(|a| (((p[a] - lo[a]) / cell_size) as usize).min(dims[a] - 1));
            (c[2] * dims[1] + c[1]) * dims[0] + c[0]
        };
        let cells: Vec<usize> = points.iter().map(cell_of).collect();
        let mut starts = vec![0u32; cell_count + 1];
        for &c in &cells {
            starts[c + 1] += 1;
        }
        for c in 0..cell_count {
            starts[c + 1] += starts[c];
        }
        let mut fill = starts.clone();
        let placeholder = IndexedPoint { point: Point3::origin(), normal: Vector3::zeros() };
        let mut sorted = vec![placeholder; points.len()];
        for (i, &c) in cells.iter().enumerate() {
            sorted[fill[c] as usize] = IndexedPoint { point: points[i], normal: normals[i] };
            fill[c] += 1;
        }
        Ok(Self { origin: lo, cell_size, dims, starts, points: sorted })
    }

    /// Indexes points without normals (for neighbourhood queries only; normals read as zero).
    pub fn from_points(points: &[Point3<f64>], cell_size: f64) -> Result<Self> {
        Self::new(points, &vec![Vector3::zeros(); points.len()], cell_size)
    }

    /// Calls `visit(point, squared_distance)` for every indexed point within `radius` of `query`.
    pub fn for_each_within(&self, query: &Point3<f64>, radius: f64, mut visit: impl FnMut(&Point3<f64>, f64)) {
        let h = self.cell_size;
        let r2 = radius * radius;
        let local = query - self.origin;
        let lo = [local.x, local.y, local.z].map(|c| ((c - radius) / h).floor() as i64);
        let hi = [local.x, local.y, local.z].map(|c| ((c + radius) / h).floor() as i64);
        let range = |a: usize| lo[a].max(0)..=hi[a].min(self.dims[a] as i64 - 1);
        for z in range(2) {
            for y in range(1) {
                let row = (z as usize * self.dims[1] + y as usize) * self.dims[0];
                let xs = range(0);
                if xs.is_empty() {
                    continue;
                }
                // The cells of one row are contiguous: one slice of points.
                let (s, e) = (self.starts[row + *xs.start() as usize], self.starts[row + *xs.end() as usize + 1]);
                for indexed in &self.points[s as usize..e as usize] {
                    let d2 = (indexed.point - query).norm_squared();
                    if d2 <= r2 {
                        visit(&indexed.point, d2);
                    }
                }
            }
        }
    }

    /// The cell side actually used, metres.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// Number of indexed points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: an index is never empty.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The indexed point at a slot returned by [`Self::nearest_within`] (`None` for any other).
    pub fn point(&self, slot: u32) -> Option<&IndexedPoint> {
        self.points.get(slot as usize)
    }

    /// The nearest indexed point within `radius` of `query`: its slot and the squared distance.
    /// `hint` (a slot, or `u32::MAX` for none) is a warm start, typically the previous
    /// iteration's match: its distance bounds the search from the start, pruning most cells.
    pub fn nearest_within(&self, query: &Point3<f64>, radius: f64, hint: u32) -> Option<(u32, f64)> {
        let h = self.cell_size;
        let local = query - self.origin;
        let fractional = [local.x / h, local.y / h, local.z / h];
        let reach = (radius / h).ceil() as i64;
        let centre = fractional.map(|f| f.floor() as i64);
        // Reject queries whose reach does not touch the grid at all.
        if (0..3).any(|a| centre[a] + reach < 0 || centre[a] - reach >= self.dims[a] as i64) {
            return None;
        }
        let mut best: Option<(u32, f64)> = None;
        let mut best_d2 = radius * radius;
        if let Some(hinted) = self.points.get(hint as usize) {
            let d2 = (hinted.point - query).norm_squared();
            if d2 <= best_d2 {
                best_d2 = d2;
                best = Some((hint, d2));
            }
        }
        for shell in 0..=reach {
            // Every cell of this shell is at least (shell − 1)·h away; stop when that beats the best.
            let shell_floor = (shell - 1).max(0) as f64 * h;
            if best.is_some() && shell_floor * shell_floor > best_d2 {
                break;
            }
            for dz in -shell..=shell {
                let z = centre[2] + dz;
                if z < 0 || z >= self.dims[2] as i64 {
                    continue;
                }
                let gap_z = axis_gap(fractional[2], z) * h;
                for dy in -shell..=shell {
                    let y = centre[1] + dy;
                    if y < 0 || y >= self.dims[1] as i64 {
                        continue;
                    }
                    let gap_y = axis_gap(fractional[1], y) * h;
                    let on_face = dz.abs() == shell || dy.abs() == shell;
                    let step = if on_face { 1 } else { (2 * shell).max(1) };
                    let mut dx = -shell;
                    while dx <= shell {
                        let x = centre[0] + dx;
                        dx += step;
                        if x < 0 || x >= self.dims[0] as i64 {
                            continue;
                        }
                        let gap_x = axis_gap(fractional[0], x) * h;
                        if gap_x * gap_x + gap_y * gap_y + gap_z * gap_z > best_d2 {
                            continue;
                        }
                        let cell = ((z as usize * self.dims[1]) + y as usize) * self.dims[0] + x as usize;
                        let (s, e) = (self.starts[cell], self.starts[cell + 1]);
                        for j in s..e {
                            let d2 = (self.points[j as usize].point - query).norm_squared();
                            if d2 <= best_d2 {
                                best_d2 = d2;
                                best = Some((j, d2));
                            }
                        }
                    }
                }
            }
        }
        best
    }
}

/// Distance, in cells, from a fractional coordinate to the cell `index` along one axis.
fn axis_gap(fractional: f64, index: i64) -> f64 {
    let lo = index as f64;
    if fractional < lo {
        lo - fractional
    } else if fractional > lo + 1.0 {
        fractional - lo - 1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_within_matches_brute_force_at_any_radius() {
        let points: Vec<Point3<f64>> = (0..2000)
            .map(|i| {
                let t = i as f64;
                Point3::new((t * 0.37).sin() * 0.1, (t * 0.11).cos() * 0.05, (t * 0.07).sin() * 0.02)
            })
            .collect();
        let normals = vec![Vector3::z(); points.len()];
        let index = VoxelIndex::new(&points, &normals, 0.004).expect("valid input");
        for (q, radius) in [
            (Point3::new(0.01, 0.02, 0.0), 0.003),
            (Point3::new(-0.05, 0.03, 0.01), 0.03),
            (Point3::new(0.2, 0.0, 0.0), 0.12),
            (Point3::new(0.0, 0.0, 0.05), 0.02),
        ] {
            let brute = points
                .iter()
                .map(|p| (p - q).norm_squared())
                .filter(|d2| *d2 <= radius * radius)
                .min_by(|a, b| a.total_cmp(b));
            let found = index.nearest_within(&q, radius, u32::MAX).map(|(_, d2)| d2);
            assert_eq!(found, brute, "query {q} radius {radius}");
            let hinted = index.nearest_within(&q, radius, 7).map(|(_, d2)| d2);
            assert_eq!(hinted, brute, "hinted query {q} radius {radius}");
            let within = points.iter().filter(|p| (*p - q).norm_squared() <= radius * radius).count();
            let mut visited = 0;
            index.for_each_within(&q, radius, |_, _| visited += 1);
            assert_eq!(visited, within, "range query {q} radius {radius}");
        }
    }
}
