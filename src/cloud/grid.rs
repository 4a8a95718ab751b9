//! A hashed voxel grid over a cloud: radius-bounded nearest-neighbour and range queries.
//!
//! Points are sorted by cell so each cell's points are contiguous in memory; a query visits the
//! 3×3×3 (or more, for radii larger than a cell) block of cells around the query point.

use nalgebra::Point3;
use std::collections::HashMap;

type CellKey = (i32, i32, i32);

/// Spatial index of a fixed set of points.
#[derive(Debug, Clone)]
pub struct SpatialGrid {
    cell_size: f64,
    /// For each occupied cell, the range of `order` holding its points.
    cells: HashMap<CellKey, (u32, u32)>,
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
        let mut keyed: Vec<(CellKey, u32)> =
            points.iter().enumerate().map(|(i, p)| (Self::key_of(p, cell_size), i as u32)).collect();
        keyed.sort_unstable();
        let mut cells = HashMap::new();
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
        let f = |c: f64| (c / cell_size).floor().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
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

    /// Up to `k` nearest points within `radius`, nearest first: (index, squared distance).
    pub fn k_nearest_within(&self, query: &Point3<f64>, k: usize, radius: f64) -> Vec<(usize, f64)> {
        let mut found = Vec::new();
        self.for_each_within(query, radius, |i, d2| found.push((i, d2)));
        found.sort_unstable_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        found.truncate(k);
        found
    }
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
}
