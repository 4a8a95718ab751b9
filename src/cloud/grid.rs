//! A hashed voxel grid over a cloud: radius-bounded nearest-neighbour and range queries.
//!
//! Points are sorted by cell so each cell's points are contiguous in memory; a query visits the
//! 3×3×3 (or more, for radii larger than a cell) block of cells around the query point.

use nalgebra::Point3;
use std::collections::HashMap;

type CellKey = (i32, i32, i32);

/// Cell keys are small integers the grid itself computes (never user input to guard against):
/// foldhash's fast hasher, not SipHash; fixed, so a grid is the same on every run.
type CellHasher = foldhash::fast::FixedState;

/// Spatial index of a fixed set of points.
#[derive(Debug, Clone)]
pub struct SpatialGrid {
    cell_size: f64,
    /// For each occupied cell, the range of `order` holding its points.
    cells: HashMap<CellKey, (u32, u32), CellHasher>,
    /// Point indices sorted by cell.
    order: Vec<u32>,
    /// The points in `order`'s order, for cache-friendly scans.
    sorted: Vec<Point3<f64>>,
}

impl SpatialGrid {
    /// Indexes `points` with cubic cells of side `cell_size` (> 0).
    pub fn new(points: &[Point3<f64>], cell_size: f64) -> Self {
        assert!(cell_size > 0.0, "cell size must be positive");
        // Keys computed once per point, not once per comparison.
        let keyed: Vec<(CellKey, u32)> =
            points.iter().enumerate().map(|(i, p)| (Self::key_of(p, cell_size), i as u32)).collect();
        let keyed = sorted_by_cell(keyed);
        let mut cells = HashMap::with_hasher(CellHasher::default());
        let mut start = 0usize;
        while start < keyed.len() {
            let k = keyed[start].0;
            let mut end = start + 1;
            while end < keyed.len() && keyed[end].0 == k {
                end += 1;
            }
            cells.insert(k, (start as u32, end as u32));
            start = end;
        }
        let order: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();
        let sorted = order.iter().map(|&i| points[i as usize]).collect();
        Self { cell_size, cells, order, sorted }
    }

    fn key_of(p: &Point3<f64>, cell_size: f64) -> CellKey {
        // ⌊c / cell⌋ saturated to i32 (NaN to 0) by a truncating cast, inline: `f64::floor` is a
        // libm call on the baseline x86-64 target, and keys are a third of building a grid.
        let f = |c: f64| {
            let t = c / cell_size;
            let truncated = t as i32;
            if f64::from(truncated) > t { truncated.saturating_sub(1) } else { truncated }
        };
        (f(p.x), f(p.y), f(p.z))
    }

    /// The cell side.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// Calls `visit(index, squared_distance)` for every point within `radius` of `query`.
    pub fn for_each_within(&self, query: &Point3<f64>, radius: f64, mut visit: impl FnMut(usize, f64)) {
        let r2 = radius * radius;
        let reach = (radius / self.cell_size).ceil() as i32;
        let (cx, cy, cz) = Self::key_of(query, self.cell_size);
        for dx in -reach..=reach {
            for dy in -reach..=reach {
                for dz in -reach..=reach {
                    let Some(&(s, e)) = self.cells.get(&(cx + dx, cy + dy, cz + dz)) else {
                        continue;
                    };
                    for j in s as usize..e as usize {
                        let d2 = (self.sorted[j] - query).norm_squared();
                        if d2 <= r2 {
                            visit(self.order[j] as usize, d2);
                        }
                    }
                }
            }
        }
    }

    /// The nearest point within `radius` of `query`: (index, squared distance).
    pub fn nearest_within(&self, query: &Point3<f64>, radius: f64) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        self.for_each_within(query, radius, |i, d2| {
            if best.is_none_or(|(bi, bd)| d2 < bd || (d2 == bd && i < bi)) {
                best = Some((i, d2));
            }
        });
        best
    }

    /// Up to `k` nearest points within `radius`, nearest first: (index, squared distance; ties
    /// by index). The query's own cell is searched first, and a cell farther than the k-th best
    /// so far is skipped.
    pub fn k_nearest_within(&self, query: &Point3<f64>, k: usize, radius: f64) -> Vec<(usize, f64)> {
        let closer = |a: &(usize, f64), b: &(usize, f64)| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0));
        // The k best so far, in order: a point is inserted only when it beats the last.
        let mut found: Vec<(usize, f64)> = Vec::with_capacity(k + 1);
        if k == 0 {
            return found;
        }
        let r2 = radius * radius;
        let reach = (radius / self.cell_size).ceil() as i32;
        let centre = Self::key_of(query, self.cell_size);
        let own = std::iter::once((0, 0, 0));
        let around = (-reach..=reach)
            .flat_map(|dx| (-reach..=reach).flat_map(move |dy| (-reach..=reach).map(move |dz| (dx, dy, dz))))
            .filter(|&d| d != (0, 0, 0));
        for (dx, dy, dz) in own.chain(around) {
            let key = (centre.0 + dx, centre.1 + dy, centre.2 + dz);
            let bound = found.last().filter(|_| found.len() == k).map_or(r2, |worst| worst.1);
            if self.box_distance_squared(query, key) > bound {
                continue;
            }
            let Some(&(s, e)) = self.cells.get(&key) else { continue };
            for j in s as usize..e as usize {
                let candidate = (self.order[j] as usize, (self.sorted[j] - query).norm_squared());
                if candidate.1 > r2 || (found.len() == k && found.last().is_some_and(|worst| closer(&candidate, worst).is_ge())) {
                    continue;
                }
                let at = found.partition_point(|kept| closer(kept, &candidate).is_lt());
                found.insert(at, candidate);
                found.truncate(k);
            }
        }
        found
    }

    /// The squared distance from `query` to the closest point of a cell.
    fn box_distance_squared(&self, query: &Point3<f64>, (x, y, z): CellKey) -> f64 {
        let axis = |q: f64, i: i32| {
            let (lo, hi) = (f64::from(i) * self.cell_size, f64::from(i + 1) * self.cell_size);
            (lo - q).max(q - hi).max(0.0)
        };
        axis(query.x, x).powi(2) + axis(query.y, y).powi(2) + axis(query.z, z).powi(2)
    }
}

/// Above this many cells per point, the dense counting sort of [`sorted_by_cell`] would spend more
/// on its table than a comparison sort on the points.
const MAX_DENSE_CELLS_PER_POINT: usize = 8;

/// `keyed` in (cell, index) order. When the occupied block of cells is small next to the number of
/// points (a cloud's bounding box in cells of about its extent / 64), a counting sort over the
/// block's cells in lexicographic order, which keeps each cell's indices in their order: the
/// same order as sorting the pairs, in linear time.
fn sorted_by_cell(mut keyed: Vec<(CellKey, u32)>) -> Vec<(CellKey, u32)> {
    let Some(&(first, _)) = keyed.first() else { return keyed };
    let (lo, hi) = keyed.iter().fold((first, first), |(lo, hi), &((x, y, z), _)| {
        ((lo.0.min(x), lo.1.min(y), lo.2.min(z)), (hi.0.max(x), hi.1.max(y), hi.2.max(z)))
    });
    let span = |a: i32, b: i32| (i64::from(b) - i64::from(a) + 1) as usize;
    let (nx, ny, nz) = (span(lo.0, hi.0), span(lo.1, hi.1), span(lo.2, hi.2));
    let dense = nx.checked_mul(ny).and_then(|n| n.checked_mul(nz));
    let Some(dense) = dense.filter(|&n| n <= MAX_DENSE_CELLS_PER_POINT * keyed.len()) else {
        keyed.sort_unstable();
        return keyed;
    };
    let offset = |v: i32, l: i32| (i64::from(v) - i64::from(l)) as usize;
    let linear = |(x, y, z): CellKey| (offset(x, lo.0) * ny + offset(y, lo.1)) * nz + offset(z, lo.2);
    let mut starts = vec![0u32; dense + 1];
    for &(key, _) in &keyed {
        starts[linear(key) + 1] += 1;
    }
    for c in 0..dense {
        starts[c + 1] += starts[c];
    }
    let mut out = vec![(first, 0u32); keyed.len()];
    for &(key, index) in &keyed {
        let slot = &mut starts[linear(key)];
        out[*slot as usize] = (key, index);
        *slot += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_within_matches_brute_force() {
        let points: Vec<Point3<f64>> = (0..500)
            .map(|i| {
                let t = i as f64;
                Point3::new((t * 0.37).sin() * 0.1, (t * 0.11).cos() * 0.1, (t * 0.07).sin() * 0.05)
            })
            .collect();
        let grid = SpatialGrid::new(&points, 0.01);
        for q in [Point3::new(0.01, 0.02, 0.0), Point3::new(-0.05, 0.03, 0.01)] {
            let brute = points
                .iter()
                .enumerate()
                .map(|(i, p)| (i, (p - q).norm_squared()))
                .filter(|(_, d2)| *d2 <= 0.03f64.powi(2))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            assert_eq!(grid.nearest_within(&q, 0.03), brute);
            let knn = grid.k_nearest_within(&q, 5, 0.03);
            assert!(knn.windows(2).all(|w| w[0].1 <= w[1].1));
            assert_eq!(knn.first().copied(), brute);
        }
        assert_eq!(grid.nearest_within(&Point3::new(1.0, 1.0, 1.0), 0.05), None);
    }

    #[test]
    fn k_nearest_within_is_the_sorted_prefix_of_every_point_within_the_radius() {
        // Duplicated points give ties in distance, broken by index.
        let points: Vec<Point3<f64>> =
            (0..300).map(|i| Point3::new(((i % 100) as f64 * 0.37).sin() * 0.05, ((i % 100) as f64 * 0.11).cos() * 0.05, 0.0)).collect();
        let grid = SpatialGrid::new(&points, 0.01);
        let q = Point3::new(0.01, 0.02, 0.0);
        let mut all: Vec<(usize, f64)> =
            points.iter().enumerate().map(|(i, p)| (i, (p - q).norm_squared())).filter(|(_, d2)| *d2 <= 0.02f64.powi(2)).collect();
        all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        assert!(all.len() > 7, "the case has more points in range than asked for");
        for k in [0, 1, 2, 7, all.len() + 3] {
            assert_eq!(grid.k_nearest_within(&q, k, 0.02), all[..k.min(all.len())].to_vec(), "k = {k}");
        }
    }

    #[test]
    fn keys_are_floors_saturated_to_i32() {
        for (c, key) in [(0.25, 2), (-0.25, -3), (-0.2, -2), (0.0, 0), (-0.0, 0), (1e30, i32::MAX), (-1e30, i32::MIN), (f64::NAN, 0)] {
            assert_eq!(SpatialGrid::key_of(&Point3::new(c, 0.0, 0.0), 0.1).0, key, "{c}");
        }
    }

    #[test]
    fn the_counting_sort_orders_as_a_comparison_sort() {
        let keyed: Vec<(CellKey, u32)> = (0..500u32).map(|i| (((i * 7 % 5) as i32 - 2, (i * 3 % 4) as i32, -((i % 3) as i32)), i)).collect();
        let mut expected = keyed.clone();
        expected.sort_unstable();
        assert_eq!(sorted_by_cell(keyed), expected, "dense block");
        let sparse: Vec<(CellKey, u32)> = (0..50u32).map(|i| (((i as i32) * 100_000, 0, (i % 2) as i32), 49 - i)).collect();
        let mut expected = sparse.clone();
        expected.sort_unstable();
        assert_eq!(sorted_by_cell(sparse), expected, "a block too large for a table");
    }
}
