//! Point-to-plane ICP of a frame's object cloud (source) to the object model (target), closing the
//! loop of section IV: after each push the object's new pose in the hand is measured, not assumed.
//!
//! Each iteration finds, for every source point moved by the current estimate, the nearest model
//! point within the correspondence distance ([`VoxelIndex`]), and takes one Gauss-Newton step on
//! Σ ρ(nᵀ(T·p − q)) with the Geman-McClure kernel ρ, restricted to the motions the caller allows
//! ([`IcpMotion`]: free, or the grasp's planar slide and turn). A match whose normals face apart
//! is rejected. It runs coarse to fine: a few cheap
//! iterations on a voxel-downsampled source against a downsampled model with the full
//! correspondence distance pull the estimate in from the controller's guess, then iterations on
//! the full source with a tight distance converge it. The normal equations are summed over fixed
//! chunks of the source (in parallel with rayon) and the chunk sums added in order, so the result
//! does not depend on the number of threads.
//!
//! The result says plainly when it must not be trusted ([`IcpStatus`]): too few correspondences,
//! a degenerate geometry (a plane, a cylinder sliding along its axis: the smallest eigenvalue of the
//! normal matrix of the allowed motions, rotations scaled by the cloud's radius, is tiny relative
//! to the largest), or no convergence within the iteration budget; and it says how uncertain the
//! estimate is (`IcpResult::covariance`, from the Gauss-Newton Hessian).

use super::icp_system::{IcpMotion, ReducedSystem, SUM_COUNT, SUM_R2, SUM_W, SUM_WR2, Sums};
use super::voxel_index::{IndexedPoint, VoxelIndex};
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
    /// Whether the model's normals point out of the surface (given with the model, as a fused
    /// model's do), so that a match can be tested for facing the same way.
    oriented: bool,
}

impl IcpTarget {
    /// Indexes the model (object frame). Normals are estimated when the cloud has none.
    pub fn new(model: &PointCloud, config: &IcpTargetConfig) -> Result<Self> {
        let oriented = model.normals().is_some();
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
        Ok(Self { fine, coarse, oriented })
    }

    /// The downsampled model of the coarse stage.
    pub(super) fn coarse_index(&self) -> &VoxelIndex {
        &self.coarse
    }

    /// The full-resolution model of the fine stage.
    pub(super) fn fine_index(&self) -> &VoxelIndex {
        &self.fine
    }

    /// Whether the model's normals are oriented (see [`IcpConfig::max_normal_angle_deg`]).
    pub(super) fn has_oriented_normals(&self) -> bool {
        self.oriented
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
    /// Whether the coarse stage runs before the fine one (false: the guess is trusted to lie
    /// within the fine stage's distance, and only that stage runs).
    pub coarse_stage: bool,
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
    /// A match whose normals (the source's, when it has them, and the target's, when they are
    /// oriented) differ by more than this is rejected, degrees: a thin blade's point must not
    /// match its back face.
    pub max_normal_angle_deg: f64,
    /// Source points closer than this share their errors (neighbouring depth pixels, one voxel
    /// of the fused model) and count as one sample in the covariance, metres.
    pub correlation_length_m: f64,
}

impl Default for IcpConfig {
    fn default() -> Self {
        Self {
            max_correspondence_m: 0.05,
            fine_correspondence_m: 0.006,
            coarse_stage: true,
            coarse_source_voxel_m: 0.01,
            fine_source_voxel_m: 0.0,
            kernel_scale_m: 0.003,
            max_iterations: 50,
            rotation_epsilon_rad: 0.01f64.to_radians(),
            translation_epsilon_m: 1e-5,
            min_inlier_ratio: 0.3,
            min_inliers: 30,
            min_conditioning: 2e-3,
            max_normal_angle_deg: 60.0,
            correlation_length_m: 0.005,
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
            self.max_normal_angle_deg,
            self.correlation_length_m,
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
    /// λmin / λmax of the final normal matrix reduced to the registration's freedoms, rotations
    /// scaled by `span_m` (0 = degenerate).
    pub conditioning: f64,
    /// RMS distance of the source points from their centroid, metres (the lever arm of rotations).
    pub span_m: f64,
    /// The moved source's centroid, target frame: the centre of the rotations of `covariance`.
    pub centroid: Point3<f64>,
    /// Covariance of the error of `target_from_source` as a small motion (ω, t) of the target
    /// frame, rotation ω about `centroid` (rad², m²; zero outside the freedoms): the residual
    /// variance times the inverse Gauss-Newton Hessian, inflated for correlated samples
    /// ([`IcpConfig::correlation_length_m`]). `None` when a freedom is unconstrained.
    pub covariance: Option<Matrix6<f64>>,
    /// The motion (ω, t) the view constrains least (the smallest eigenvalue of the reduced
    /// normal matrix; ω times `span_m` and t together of unit norm): what a `Degenerate` status
    /// could not observe.
    pub weakest_motion: Option<Vector6<f64>>,
}

/// Registers `source` to `target` starting from `initial_target_from_source` (the controller's
/// expected motion), finding only the motions `motion` allows. Errors only on an unusable
/// configuration; bad geometry is a status.
pub fn register(
    source: &PointCloud,
    target: &IcpTarget,
    initial_target_from_source: &Pose,
    motion: IcpMotion,
    config: &IcpConfig,
) -> Result<IcpResult> {
    config.validate()?;
    let coarse_source = voxel_downsample(source, config.coarse_source_voxel_m);
    let fine_source = if config.fine_source_voxel_m > 0.0 {
        Cow::Owned(voxel_downsample(source, config.fine_source_voxel_m))
    } else {
        Cow::Borrowed(source)
    };
    let basis = motion.basis();
    let min_normal_cosine = if target.oriented { config.max_normal_angle_deg.to_radians().cos() } else { -1.0 };
    let mut pose = *initial_target_from_source;
    let coarse = Stage {
        index: &target.coarse,
        radius: config.max_correspondence_m,
        kernel: 3.0 * config.kernel_scale_m,
        basis: &basis,
        min_normal_cosine,
    };
    let coarse_iterations = if config.coarse_stage { coarse.run(&coarse_source, &mut pose, config).1 } else { 0 };
    let fine = Stage {
        index: &target.fine,
        radius: config.fine_correspondence_m,
        kernel: config.kernel_scale_m,
        basis: &basis,
        min_normal_cosine,
    };
    let (linearised, fine_iterations, converged) = fine.run(&fine_source, &mut pose, config);

    let Linearised { sums, centroid, span, matches } = linearised;
    let points = fine_source.points();
    let inliers = sums[SUM_COUNT] as usize;
    let inlier_ratio = inliers as f64 / points.len() as f64;
    let rmse = if inliers > 0 { (sums[SUM_R2] / inliers as f64).sqrt() } else { 0.0 };
    let system = ReducedSystem::new(&sums, &basis, span);
    let conditioning = system.conditioning();
    let weakest_motion = system.weakest_motion();
    let variance = sums[SUM_WR2] / (sums[SUM_W] - basis.len() as f64).max(1.0);
    let inflation = inliers as f64 / independent_samples(points, &matches, &pose, config.correlation_length_m).max(1) as f64;
    let covariance = system.covariance(variance, inflation.max(1.0));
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
        span_m: span,
        centroid,
        covariance,
        weakest_motion,
    })
}

/// The number of cells of side `correlation_length_m` the matched source points (moved by
/// `pose`) occupy: neighbouring depth pixels share their errors (the sensor's and the fused
/// model's), so they count as one sample per cell.
fn independent_samples(points: &[Point3<f64>], matches: &[u32], pose: &Pose, correlation_length_m: f64) -> usize {
    let cells: std::collections::HashSet<[i64; 3], foldhash::fast::FixedState> = points
        .iter()
        .zip(matches)
        .filter(|(_, m)| **m != u32::MAX)
        .map(|(p, _)| {
            let moved = pose * p;
            [0, 1, 2].map(|a| (moved[a] / correlation_length_m).floor() as i64)
        })
        .collect();
    cells.len()
}

/// One coarse-to-fine stage: an index, a correspondence distance, a kernel scale, the freedoms
/// and the normal compatibility a match needs.
struct Stage<'a> {
    index: &'a VoxelIndex,
    radius: f64,
    kernel: f64,
    basis: &'a [Vector6<f64>],
    /// A match whose normals (source moved, target) have a smaller cosine is rejected.
    min_normal_cosine: f64,
}

/// One linearisation at a pose: its sums, the moved source's centroid and span, and each source
/// point's match (`u32::MAX` for none).
struct Linearised {
    sums: Sums,
    centroid: Point3<f64>,
    span: f64,
    matches: Vec<u32>,
}

impl Stage<'_> {
    /// Iterates to convergence; returns the last linearisation (at the final pose), the
    /// iterations and whether the steps became small.
    fn run(&self, source: &PointCloud, pose: &mut Pose, config: &IcpConfig) -> (Linearised, usize, bool) {
        let mut matches = vec![u32::MAX; source.len()];
        for iteration in 1..=config.max_iterations {
            let (centroid, span) = centroid_and_span(source.points(), pose);
            let sums = self.linearise(source, pose, &centroid, &mut matches);
            let Some(step) = ReducedSystem::new(&sums, self.basis, span).step() else {
                return (Linearised { sums, centroid, span, matches }, iteration, false);
            };
            let rotation = Vector3::new(step[0], step[1], step[2]);
            let translation = Vector3::new(step[3], step[4], step[5]);
            let increment = Translation3::from(centroid.coords + translation)
                * UnitQuaternion::from_scaled_axis(rotation)
                * Translation3::from(-centroid.coords);
            *pose = increment * *pose;
            // The last sums are kept: a step this small changes them negligibly.
            if rotation.norm() < config.rotation_epsilon_rad && translation.norm() < config.translation_epsilon_m {
                return (Linearised { sums, centroid, span, matches }, iteration, true);
            }
        }
        let (centroid, span) = centroid_and_span(source.points(), pose);
        let sums = self.linearise(source, pose, &centroid, &mut matches);
        (Linearised { sums, centroid, span, matches }, config.max_iterations, false)
    }

    /// The normal equations of the point-to-plane residuals at `pose`, rotations about `centroid`.
    /// `matches` holds each point's previous match (warm start of the search) and is updated.
    fn linearise(&self, source: &PointCloud, pose: &Pose, centroid: &Point3<f64>, matches: &mut [u32]) -> Sums {
        let sigma2 = self.kernel * self.kernel;
        let source_normals = source.normals().filter(|_| self.min_normal_cosine > -1.0);
        let partials: Vec<Sums> = source
            .points()
            .par_chunks(CHUNK)
            .zip(matches.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(chunk_index, (chunk, chunk_matches))| {
                let mut s = [0.0; 31];
                for (offset, (p, previous)) in chunk.iter().zip(chunk_matches.iter_mut()).enumerate() {
                    let moved = pose * p;
                    let moved_normal = source_normals.map(|normals| pose.rotation * normals[chunk_index * CHUNK + offset]);
                    let found = find_match(self.index, &moved, moved_normal, (self.radius, self.min_normal_cosine), *previous);
                    let Some(found) = found.filter(|m| m.faces_alike) else {
                        *previous = u32::MAX;
                        continue;
                    };
                    *previous = found.slot;
                    let (n, r) = (found.point.normal, found.residual(&moved));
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
                    s[SUM_R2] += r * r;
                    s[SUM_COUNT] += 1.0;
                    s[SUM_WR2] += w * r * r;
                    s[SUM_W] += w;
                }
                s
            })
            .collect();
        let mut total = [0.0; 31];
        for part in &partials {
            for (t, v) in total.iter_mut().zip(part) {
                *t += v;
            }
        }
        total
    }
}

/// A source point's match in a model index.
pub(super) struct Match<'a> {
    /// The model point's slot in the index.
    pub(super) slot: u32,
    /// The model point with its normal.
    pub(super) point: &'a IndexedPoint,
    /// Whether it faces the way the source point does (always, when the source point has no
    /// normal): a thin wall's other side is not this point's surface.
    pub(super) faces_alike: bool,
}

impl Match<'_> {
    /// The point-to-plane residual of `moved` (the source point, moved) against the match.
    pub(super) fn residual(&self, moved: &Point3<f64>) -> f64 {
        self.point.normal.dot(&(moved - self.point.point))
    }
}

/// The nearest model point within `radius` of `moved` (searched from `hint`, a slot or
/// `u32::MAX`), and whether its normal and `moved_normal` are within `min_normal_cosine`.
pub(super) fn find_match<'a>(
    index: &'a VoxelIndex,
    moved: &Point3<f64>,
    moved_normal: Option<Vector3<f64>>,
    (radius, min_normal_cosine): (f64, f64),
    hint: u32,
) -> Option<Match<'a>> {
    let (slot, _) = index.nearest_within(moved, radius, hint)?;
    let point = index.point(slot)?;
    let faces_alike = moved_normal.is_none_or(|n| n.dot(&point.normal) >= min_normal_cosine);
    Some(Match { slot, point, faces_alike })
}

/// The moved points' centroid and their RMS distance from it, metres (at least a micrometre).
fn centroid_and_span(points: &[Point3<f64>], pose: &Pose) -> (Point3<f64>, f64) {
    let sum: Vector3<f64> = points.iter().map(|p| pose.rotation * p.coords).sum();
    let centroid = Point3::from(sum / points.len() as f64 + pose.translation.vector);
    let squares: f64 = points.iter().map(|p| (pose * p - centroid).norm_squared()).sum();
    (centroid, (squares / points.len() as f64).sqrt().max(1e-6))
}
