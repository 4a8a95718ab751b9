//! How densely a cloud samples its surface, which sets the planner's cell size: the configured
//! resolution, or 1.5 times the typical spacing of the samples when they are sparser than that
//! (a cell should hold a sample wherever there is surface).

use crate::cloud::PointCloud;
use nalgebra::Point3;
use std::collections::HashMap;

/// How many points the estimates look at: every k-th point of the cloud, so the same cloud gives
/// the same figure.
const SAMPLES: usize = 200;

/// Cells are this many times the typical sample spacing at least.
const CELLS_PER_SPACING: f64 = 1.5;

/// The cell size for a cloud of typical sample spacing `spacing` at `resolution`.
pub(super) fn cell_for_spacing(resolution: f64, spacing: f64) -> f64 {
    resolution.max(CELLS_PER_SPACING * spacing)
}

/// The cell size for `cloud` at `resolution`: [`cell_for_spacing`] of its [`typical_spacing`].
/// A dense cloud (the common case: the median spacing is within the resolution's reach) is told
/// by one pass over its points instead of an index of them all.
pub(super) fn cell_size(cloud: &PointCloud, resolution: f64) -> f64 {
    if denser_than(cloud, resolution / CELLS_PER_SPACING) {
        resolution
    } else {
        cell_for_spacing(resolution, typical_spacing(cloud))
    }
}

/// The sampled points of `cloud` (every k-th, about [`SAMPLES`]).
fn sampled(cloud: &PointCloud) -> impl Iterator<Item = usize> {
    (0..cloud.len()).step_by((cloud.len() / SAMPLES).max(1))
}

/// A median nearest-neighbour spacing of the cloud over its sampled points (those with a
/// neighbour within 1/64 of the cloud's diagonal).
pub(super) fn typical_spacing(cloud: &PointCloud) -> f64 {
    let (lo, hi) = cloud.bounds();
    let diagonal = (hi - lo).norm().max(1e-6);
    let grid = crate::cloud::SpatialGrid::new(cloud.points(), diagonal / 64.0);
    let mut spacings: Vec<f64> = sampled(cloud)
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

/// Whether [`typical_spacing`] is at most `radius`: more than half of the sampled points have
/// another point within `radius`. One pass over the cloud, each point looked up in a hash of the
/// voxels (of side `radius`) around the sampled points, stopping once enough have a neighbour.
fn denser_than(cloud: &PointCloud, radius: f64) -> bool {
    if !(radius.is_finite() && radius > 0.0) {
        return false;
    }
    let points = cloud.points();
    let samples: Vec<usize> = sampled(cloud).collect();
    // Every voxel within one of a sampled point's lists it (a point within `radius` of it lies in
    // one), as runs of (voxel, sample) pairs sorted by voxel, found through a hash of the runs.
    let mut listed: Vec<(u64, usize)> = Vec::with_capacity(27 * samples.len());
    for (k, &i) in samples.iter().enumerate() {
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    listed.push((voxel_key(&points[i], radius, [dx, dy, dz]), k));
                }
            }
        }
    }
    listed.sort_unstable();
    let mut runs: HashMap<u64, (usize, usize), foldhash::fast::FixedState> = HashMap::with_capacity_and_hasher(listed.len(), Default::default());
    for (at, &(key, _)) in listed.iter().enumerate() {
        runs.entry(key).or_insert((at, at)).1 = at + 1;
    }
    let needed = samples.len() / 2 + 1;
    let (mut found, mut count) = (vec![false; samples.len()], 0);
    for (i, p) in points.iter().enumerate() {
        let Some(&(first, end)) = runs.get(&voxel_key(p, radius, [0, 0, 0])) else { continue };
        for &(_, k) in &listed[first..end] {
            if !found[k] && samples[k] != i && (points[samples[k]] - p).norm_squared() <= radius * radius {
                found[k] = true;
                count += 1;
                if count >= needed {
                    return true;
                }
            }
        }
    }
    false
}

/// The key of the voxel (of side `size`) `offset` voxels from the one holding `p`: 21 bits of
/// each coordinate. Voxels 2²¹ apart share a key, which only offers a lookup more candidates for
/// its exact distance test (coordinates beyond an object's saturate; the planner refuses them).
fn voxel_key(p: &Point3<f64>, size: f64, offset: [i64; 3]) -> u64 {
    const BITS: u32 = 21;
    let axis = |v: f64, d: i64| (((v / size).floor() as i64).wrapping_add(d) as u64) & ((1 << BITS) - 1);
    axis(p.x, offset[0]) | axis(p.y, offset[1]) << BITS | axis(p.z, offset[2]) << (2 * BITS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    /// A square grid of points `step` apart in the plane z = 0, `n` × `n`.
    fn lattice(n: usize, step: f64) -> PointCloud {
        let points = (0..n * n).map(|k| Point3::new((k % n) as f64 * step, (k / n) as f64 * step, 0.0)).collect();
        PointCloud::new(points, None).unwrap()
    }

    #[test]
    fn the_density_test_agrees_with_the_median_spacing() {
        for step in [0.0005, 0.001, 0.0013, 0.002, 0.004] {
            let cloud = lattice(60, step);
            let spacing = typical_spacing(&cloud);
            assert!((spacing - step).abs() < 1e-9, "spacing {spacing} of a {step} m lattice");
            for radius in [0.0009, 0.0012, 0.0025] {
                assert_eq!(denser_than(&cloud, radius), spacing <= radius, "step {step}, radius {radius}");
            }
        }
    }

    #[test]
    fn the_cell_is_the_resolution_for_a_dense_cloud_and_wider_for_a_sparse_one() {
        assert_eq!(cell_size(&lattice(60, 0.001), 0.002), 0.002);
        assert!((cell_size(&lattice(60, 0.004), 0.002) - 0.006).abs() < 1e-9);
        assert!((cell_size(&lattice(60, 0.0013), 0.002) - 0.002).abs() < 1e-9);
        assert!((cell_size(&lattice(60, 0.0014), 0.002) - 0.0021).abs() < 1e-9);
    }
}
