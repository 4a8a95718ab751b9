//! Point-to-plane ICP of a frame's object cloud (source) to the object model (target), closing the
//! loop of section IV: after each push the object's new pose in the hand is measured, not assumed.
//!
//! Each iteration finds, for every source point moved by the current estimate, the nearest model
//! point within the correspondence distance ([`VoxelIndex`]), and takes one Gauss-Newton step on
//! Σ ρ(nᵀ(T·p − q)) with the Geman-McClure kernel ρ. It runs coarse to fine: a few cheap
//! iterations on a voxel-downsampled source against a downsampled model with the full
//! correspondence distance pull the estimate in from the controller's guess, then iterations on
//! the full source with a tight distance converge it. The normal equations are summed over fixed
//! chunks of the source (in parallel with rayon) and the chunk sums added in order, so the result
//! does not depend on the number of threads.
//!
//! The result says plainly when it must not be trusted ([`IcpStatus`]): too few correspondences,
//! a degenerate geometry (a plane, a cylinder sliding along its axis: the smallest eigenvalue of the
//! 6×6 normal matrix, rotations scaled by the cloud's radius, is tiny relative to the largest), or
//! no convergence within the iteration budget.

use super::voxel_index::VoxelIndex;
use crate::cloud::{PointCloud, estimate_normals, voxel_downsample};
use crate::geometry::Pose;
use crate::{Error, Result};
use nalgebra::{Matrix6, Point3, Translation3, UnitQuaternion, Vector3, Vector6};
use rayon::prelude::*;
use std::borrow::Cow;

/// Source points per reduction chunk (fixed, so sums are identical for any thread count).
const CHUNK: usize = 256;

/// How the registration target (the object model) is indexed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpTargetConfig {
    /// Cell side of the fine index, metres.
    pub fine_cell_m: f64,
    /// Voxel size the model is downsampled to for the fine index, metres (0 = every point).
    pub fine_voxel_m: f64,
    /// Voxel size of the downsampled model used by the coarse stage, metres.
    pub coarse_voxel_m: f64,
    /// Neighbours and radius (metres) for model normals when the model has none.
    pub normal_neighbours: usize,
    /// Radius of the normal estimation neighbourhood, metres.
    pub normal_radius_m: f64,
}

impl Default for IcpTargetConfig {
    fn default() -> Self {
        Self {
            fine_cell_m: 0.004,
            fine_voxel_m: 0.0,
            coarse_voxel_m: 0.005,
            normal_neighbours: 20,
            normal_radius_m: 0.01,
        }
    }
}

/// The object model prepared for registration: built once per model update, reused per frame.
#[derive(Debug, Clone)]
pub struct IcpTarget {
    fine: VoxelIndex,
    coarse: VoxelIndex,
}

impl IcpTarget {
    /// Indexes the model (object frame). Normals are estimated when the cloud has none.
    pub fn new(model: &PointCloud, config: &IcpTargetConfig) -> Result<Self> {
        let model = match model.normals() {
            Some(_) => model.clone(),
            None => {
                let normals = estimate_normals(model, config.normal_neighbours, config.normal_radius_m, None);
                model.clone().with_normals(normals)?
            }
        };
        let fine_model =
            if config.fine_voxel_m > 0.0 { voxel_downsample(&model, config.fine_voxel_m) } else { model.clone() };
        let fine_normals = fine_model.normals().ok_or_else(|| Error::InvalidCloud("model has no normals".into()))?;
        let fine = VoxelIndex::new(fine_model.points(), fine_normals, config.fine_cell_m)?;
        let down = voxel_downsample(&model, config.coarse_voxel_m);
        let down_normals = down.normals().ok_or_else(|| Error::InvalidCloud("model has no normals".into()))?;
        let coarse = VoxelIndex::new(down.points(), down_normals, 3.0 * config.coarse_voxel_m)?;
        Ok(Self { fine, coarse })
    }

    /// Number of model points.
    pub fn len(&self) -> usize {
        self.fine.len()
    }

    /// Always false: a target is never empty.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// Parameters of one registration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpConfig {
    /// Correspondence distance of the coarse stage: how far the guess may be off, metres.
    pub max_correspondence_m: f64,
    /// Correspondence distance of the fine stage, metres (inliers are counted at this distance).
    pub fine_correspondence_m: f64,
    /// Source voxel size of the coarse stage, metres.
    pub coarse_source_voxel_m: f64,
    /// Source voxel size of the fine stage, metres (0 = every point).
    pub fine_source_voxel_m: f64,
    /// Scale σ of the Geman-McClure kernel of the fine stage, metres (the coarse stage uses 3σ).
    pub kernel_scale_m: f64,
    /// Iteration budget per stage.
    pub max_iterations: usize,
    /// Converged when a step rotates less than this, radians ...
    pub rotation_epsilon_rad: f64,
    /// ... and translates less than this, metres.
    pub translation_epsilon_m: f64,
    /// Fewer inliers than this fraction of the source: [`IcpStatus::InsufficientOverlap`].
    pub min_inlier_ratio: f64,
    /// Fewer inliers than this count: [`IcpStatus::InsufficientOverlap`].
    pub min_inliers: usize,
    /// Conditioning (λmin / λmax of the scaled normal matrix) below this: [`IcpStatus::Degenerate`].
    pub min_conditioning: f64,
}

impl Default for IcpConfig {
    fn default() -> Self {
        Self {
            max_correspondence_m: 0.05,
            fine_correspondence_m: 0.006,
            coarse_source_voxel_m: 0.01,
            fine_source_voxel_m: 0.0,
            kernel_scale_m: 0.003,
            max_iterations: 50,
            rotation_epsilon_rad: 0.01f64.to_radians(),
            translation_epsilon_m: 1e-5,
            min_inlier_ratio: 0.3,
            min_inliers: 30,
            min_conditioning: 2e-3,
        }
    }
}

impl IcpConfig {
    fn validate(&self) -> Result<()> {
        let positive = [
            self.max_correspondence_m,
            self.fine_correspondence_m,
            self.coarse_source_voxel_m,
            self.kernel_scale_m,
            self.rotation_epsilon_rad,
            self.translation_epsilon_m,
        ];
        if positive.iter().any(|v| !(v.is_finite() && *v > 0.0))
            || !(self.fine_source_voxel_m.is_finite() && self.fine_source_voxel_m >= 0.0)
            || self.max_iterations == 0
        {
            return Err(Error::InvalidConfig(format!("unusable ICP configuration {self:?}")));
        }
        Ok(())
    }
}

/// Whether an ICP result can be trusted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IcpStatus {
    /// Converged on a well-conditioned geometry with enough overlap.
    Converged,
    /// The iteration budget ran out before the steps became small.
    NotConverged,
    /// The geometry leaves a motion unconstrained (a plane, a slide along a symmetry axis).
    Degenerate,
    /// Too few source points found a model point within the fine correspondence distance.
    InsufficientOverlap,
}

/// The outcome of [`register`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpResult {
    /// Maps source coordinates to target (model) coordinates.
    pub target_from_source: Pose,
    /// `status == IcpStatus::Converged`.
    pub converged: bool,
    /// Whether and why not to trust the result.
    pub status: IcpStatus,
    /// Gauss-Newton iterations run (both stages).
    pub iterations: usize,
    /// Source points with a model point within the fine correspondence distance.
    pub inliers: usize,
    /// `inliers` / source points of the fine stage.
    pub inlier_ratio: f64,
    /// Root mean square point-to-plane residual of the inliers, metres.
    pub rmse: f64,
    /// λmin / λmax of the final 6×6 normal matrix with rotations scaled by `span_m` (0 = degenerate).
    pub conditioning: f64,
    /// RMS distance of the source points from their centroid, metres (the lever arm of rotations).
    pub span_m: f64,
}

/// Sums of one chunk: H's upper triangle (21), g (6), Σ r² (unweighted), inlier count.
type Sums = [f64; 29];

/// Registers `source` to `target` starting from `initial_target_from_source` (the controller's
/// expected motion). Errors only on an unusable configuration; bad geometry is a status.
pub fn register(
    source: &PointCloud,
    target: &IcpTarget,
    initial_target_from_source: &Pose,
    config: &IcpConfig,
) -> Result<IcpResult> {
    config.validate()?;
    let coarse_source = voxel_downsample(source, config.coarse_source_voxel_m);
    let fine_source = if config.fine_source_voxel_m > 0.0 {
        Cow::Owned(voxel_downsample(source, config.fine_source_voxel_m))
    } else {
        Cow::Borrowed(source)
    };
    let mut pose = *initial_target_from_source;
    let coarse =
        Stage { index: &target.coarse, radius: config.max_correspondence_m, kernel: 3.0 * config.kernel_scale_m };
    let (_, coarse_iterations, _) = coarse.run(coarse_source.points(), &mut pose, config);
    let fine = Stage { index: &target.fine, radius: config.fine_correspondence_m, kernel: config.kernel_scale_m };
    let (sums, fine_iterations, converged) = fine.run(fine_source.points(), &mut pose, config);

    let points = fine_source.points();
    let inliers = sums[28] as usize;
    let inlier_ratio = inliers as f64 / points.len() as f64;
    let rmse = if inliers > 0 { (sums[27] / inliers as f64).sqrt() } else { 0.0 };
    let span_m = span_of(points, &pose, &centroid_of(points, &pose));
    let conditioning = conditioning_of(&sums, span_m);
    let status = if inliers < config.min_inliers || inlier_ratio < config.min_inlier_ratio {
        IcpStatus::InsufficientOverlap
    } else if conditioning < config.min_conditioning {
        IcpStatus::Degenerate
    } else if !converged {
        IcpStatus::NotConverged
    } else {
        IcpStatus::Converged
    };
    Ok(IcpResult {
        target_from_source: pose,
        converged: status == IcpStatus::Converged,
        status,
        iterations: coarse_iterations + fine_iterations,
        inliers,
        inlier_ratio,
        rmse,
        conditioning,
        span_m,
    })
}

/// One coarse-to-fine stage: an index, a correspondence distance and a kernel scale.
struct Stage<'a> {
    index: &'a VoxelIndex,
    radius: f64,
    kernel: f64,
}

impl Stage<'_> {
    /// Iterates to convergence; returns the sums of the last linearisation (at the final pose),
    /// the iterations and whether the steps became small.
    fn run(&self, points: &[Point3<f64>], pose: &mut Pose, config: &IcpConfig) -> (Sums, usize, bool) {
        let mut matches = vec![u32::MAX; points.len()];
        for iteration in 1..=config.max_iterations {
            let centroid = centroid_of(points, pose);
            let sums = self.linearise(points, pose, &centroid, &mut matches);
            let Some(step) = solve(&sums, span_of(points, pose, &centroid)) else {
                return (sums, iteration, false);
            };
            let rotation = Vector3::new(step[0], step[1], step[2]);
            let translation = Vector3::new(step[3], step[4], step[5]);
            let increment = Translation3::from(centroid.coords + translation)
                * UnitQuaternion::from_scaled_axis(rotation)
                * Translation3::from(-centroid.coords);
            *pose = increment * *pose;
            // The last sums are kept: a step this small changes them negligibly.
            if rotation.norm() < config.rotation_epsilon_rad && translation.norm() < config.translation_epsilon_m {
                return (sums, iteration, true);
            }
        }
        let centroid = centroid_of(points, pose);
        (self.linearise(points, pose, &centroid, &mut matches), config.max_iterations, false)
    }

    /// The normal equations of the point-to-plane residuals at `pose`, rotations about `centroid`.
    /// `matches` holds each point's previous match (warm start of the search) and is updated.
    fn linearise(&self, points: &[Point3<f64>], pose: &Pose, centroid: &Point3<f64>, matches: &mut [u32]) -> Sums {
        let sigma2 = self.kernel * self.kernel;
        let partials: Vec<Sums> = points
            .par_chunks(CHUNK)
            .zip(matches.par_chunks_mut(CHUNK))
            .map(|(chunk, chunk_matches)| {
                let mut s = [0.0; 29];
                for (p, previous) in chunk.iter().zip(chunk_matches.iter_mut()) {
                    let moved = pose * p;
                    let found = self.index.nearest_within(&moved, self.radius, *previous);
                    let Some((slot, hit)) = found.and_then(|(slot, _)| Some((slot, self.index.point(slot)?))) else {
                        *previous = u32::MAX;
                        continue;
                    };
                    *previous = slot;
                    let n = hit.normal;
                    let r = n.dot(&(moved - hit.point));
                    let a = (moved - centroid).cross(&n);
                    let j = [a.x, a.y, a.z, n.x, n.y, n.z];
                    let denom = sigma2 + r * r;
                    let w = sigma2 * sigma2 / (denom * denom);
                    let mut k = 0;
                    for (row, &j_row) in j.iter().enumerate() {
                        let wj = w * j_row;
                        for &j_col in &j[row..] {
                            s[k] += wj * j_col;
                            k += 1;
                        }
                        s[21 + row] += wj * r;
                    }
                    s[27] += r * r;
                    s[28] += 1.0;
                }
                s
            })
            .collect();
        let mut total = [0.0; 29];
        for part in &partials {
            for (t, v) in total.iter_mut().zip(part) {
                *t += v;
            }
        }
        total
    }
}

fn hessian_of(sums: &Sums) -> Matrix6<f64> {
    let mut h = Matrix6::zeros();
    let mut k = 0;
    for row in 0..6 {
        for col in row..6 {
            h[(row, col)] = sums[k];
            h[(col, row)] = sums[k];
            k += 1;
        }
    }
    h
}

/// Eigenvalues below this fraction of the largest are treated as unconstrained by [`solve`].
const NULL_SPACE: f64 = 1e-6;

/// The rotation block of H scaled by 1 / `span`, so rotations and translations compare.
fn scaled_hessian(sums: &Sums, span: f64) -> Matrix6<f64> {
    let mut h = hessian_of(sums);
    for row in 0..6 {
        for col in 0..6 {
            let scale = if row < 3 { 1.0 / span } else { 1.0 } * if col < 3 { 1.0 / span } else { 1.0 };
            h[(row, col)] *= scale;
        }
    }
    h
}

/// The Gauss-Newton step δ = −H⁺ g, with the pseudo-inverse truncated to the constrained
/// directions: a motion the geometry does not observe (a plane's in-plane slide) keeps the guess
/// instead of taking a wild step. `None` with fewer than six correspondences.
fn solve(sums: &Sums, span: f64) -> Option<Vector6<f64>> {
    if sums[28] < 6.0 {
        return None;
    }
    let unscale = Vector6::new(1.0 / span, 1.0 / span, 1.0 / span, 1.0, 1.0, 1.0);
    let g = Vector6::from_column_slice(&sums[21..27]).component_mul(&unscale);
    let eigen = scaled_hessian(sums, span).symmetric_eigen();
    let largest = eigen.eigenvalues.max();
    if largest.is_nan() || largest <= 0.0 {
        return None;
    }
    let mut step_scaled = Vector6::zeros();
    for (i, &lambda) in eigen.eigenvalues.iter().enumerate() {
        if lambda > NULL_SPACE * largest {
            let v = eigen.eigenvectors.column(i);
            step_scaled -= v * (v.dot(&g) / lambda);
        }
    }
    let step = step_scaled.component_mul(&unscale);
    step.iter().all(|v| v.is_finite()).then_some(step)
}

/// λmin / λmax of H with the rotation block scaled by 1 / `span` (units made comparable).
fn conditioning_of(sums: &Sums, span: f64) -> f64 {
    if sums[28] < 6.0 {
        return 0.0;
    }
    let eigen = scaled_hessian(sums, span).symmetric_eigen().eigenvalues;
    let max = eigen.max();
    if max <= 0.0 { 0.0 } else { (eigen.min() / max).max(0.0) }
}

/// RMS distance of the moved points from `centroid`, metres (at least a micrometre).
fn span_of(points: &[Point3<f64>], pose: &Pose, centroid: &Point3<f64>) -> f64 {
    let sum: f64 = points.iter().map(|p| (pose * p - centroid).norm_squared()).sum();
    (sum / points.len() as f64).sqrt().max(1e-6)
}

fn centroid_of(points: &[Point3<f64>], pose: &Pose) -> Point3<f64> {
    let sum: Vector3<f64> = points.iter().map(|p| pose.rotation * p.coords).sum();
    Point3::from(sum / points.len() as f64 + pose.translation.vector)
}
