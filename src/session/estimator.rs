//! The perception side of the loop: each observation's frames are filtered, segmented, registered
//! to the fused object model by ICP from the expected object pose, fused into it, and turned into
//! the grasp estimate c = <p, α> the planner starts from.

use super::overlap_gate::{overlap_gate, seen_overlap};
use super::refusal::refusal;
use super::hypotheses::{is_tight_fit, least_surprising, most_plausible};
use super::object_view::{clear_of_the_grippers, object_view, ObjectView};
use super::perception_config::PerceptionConfig;
use super::robot_bodies::{RobotFilterModel, RobotView};
use super::robot_surface::RobotSurfaceModel;
use super::{PlanningModel, SessionConfig};
use crate::cloud::PointCloud;
use crate::geometry::{PlanarGrasp, Pose, SlidingPlane};
use crate::perception::{
    estimate_grasp, fit_to_free_space, planar_grasp, register, DepthFrame, DepthViewSpace, FusedModel, GraspEstimate, IcpConfig, IcpMotion, IcpResult, IcpStatus,
    HiddenBodies, IcpTarget, RobotBody, relocalise, with_view_like_normals,
};
use crate::{Error, Result};
use std::sync::Arc;

/// One estimate of the grasp.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// The grasp, its uncertainty and the object's pose in the fingertip frame.
    pub grasp: GraspEstimate,
    /// The object's pose in the world.
    pub object_in_world: Pose,
    /// The registration (None for the first view, which defines the model).
    pub registration: Option<IcpResult>,
    /// Points in the fused model after this observation.
    pub model_points: usize,
}

impl Estimate {
    /// What a step record keeps of it, with the timestamps of the frames behind it.
    pub(super) fn record(&self, frame_times: &[f64]) -> crate::record::EstimateRecord {
        crate::record::EstimateRecord {
            grasp: crate::record::GraspRecord::new(&self.grasp.grasp, &self.grasp.object_in_fingertip),
            position_sigma_m: self.grasp.position_sigma_m,
            angle_sigma_rad: self.grasp.angle_sigma_rad,
            icp: self.registration.as_ref().map(|r| crate::record::IcpRecord {
                converged: r.converged,
                status: format!("{:?}", r.status),
                iterations: r.iterations,
                inlier_ratio: r.inlier_ratio,
                rmse: r.rmse,
            }),
            model_points: self.model_points,
            frame_times: frame_times.to_vec(),
        }
    }
}

/// What an observation gave.
#[derive(Debug, Clone)]
pub enum Observation {
    /// A trusted estimate.
    Estimated(Estimate),
    /// Nothing trustworthy: look again before acting.
    Failed(String),
    /// A confident registration far from any plausible motion: trusted only when the next
    /// look agrees with it.
    Unconfirmed(String),
    /// The object is no longer where the grasp holds it.
    Lost(String),
}

/// The fused object model and the grasp estimates made against it.
#[derive(Debug, Clone)]
pub struct GraspEstimator {
    config: PerceptionConfig,
    plane: SlidingPlane,
    model: FusedModel,
    target: Option<IcpTarget>,
    frames_seen: u64,
    /// What the fused frames saw of the space around the object.
    space: Arc<DepthViewSpace>,
    /// The grasp of the last fused estimate: where the planned motion starts.
    last_grasp: Option<PlanarGrasp>,
    /// A registered grasp far from any plausible motion, waiting for a second look to agree.
    unconfirmed: Option<GraspEstimate>,
    /// The robot model the URDF filter renders into each frame.
    robot_filter: Arc<RobotFilterModel>,
    /// The robot's surface each frame's camera pose is refined on.
    robot_surface: Arc<RobotSurfaceModel>,
    /// A known model of the object (object frame) every view is registered to
    /// ([`Self::register_views_to`]); `None` when the first view defines the model.
    known_model: Option<IcpTarget>,
    /// The object points of the last frame (world frame), when it had any, and the camera pose
    /// they were placed with.
    last_view: Option<(PointCloud, Pose)>,
}

impl GraspEstimator {
    /// An estimator reporting grasps in `plane` (the task's sliding plane).
    pub fn new(config: PerceptionConfig, plane: SlidingPlane) -> Result<Self> {
        let model = FusedModel::new(config.fusion)?;
        let tolerance = config.robot_depth_tolerance_m;
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(Error::InvalidConfig(format!("[perception] robot_depth_tolerance_m must be ≥ 0 m, got {tolerance}")));
        }
        let clearance = config.finger_clearance_m;
        if !(clearance.is_finite() && clearance >= 0.0) {
            return Err(Error::InvalidConfig(format!("[perception] finger_clearance_m must be ≥ 0 m, got {clearance}")));
        }
        let robot_filter = Arc::new(RobotFilterModel::yumi(config.robot_margin_m)?);
        let robot_surface = RobotSurfaceModel::yumi()?;
        Ok(Self {
            config,
            plane,
            model,
            target: None,
            frames_seen: 0,
            space: Arc::default(),
            last_grasp: None,
            unconfirmed: None,
            robot_filter,
            robot_surface,
            known_model: None,
            last_view: None,
        })
    }

    /// The estimator of a session: with [`SessionConfig::perception`], and a known planning
    /// model every view is registered to ([`Self::register_views_to`]).
    pub fn for_session(config: &SessionConfig, plane: SlidingPlane) -> Result<Self> {
        let mut estimator = Self::new(config.perception.clone(), plane)?;
        if let PlanningModel::Known(model) = &config.planning_model {
            estimator.register_views_to(model)?;
        }
        Ok(estimator)
    }

    /// With a known model of the object (`plan_on = "model"`), the object's pose in the hand at
    /// the start is not taken as given (issue 15, item 5): the first view is registered to
    /// `model` (object frame), from the stated grasp and by a search of the sliding plane around
    /// it, and fused where that registration puts it; later views are registered to `model` too.
    /// Without, the first view defines the model at the stated grasp and later views register to
    /// the fused ones. The model's normals are estimated as the views' are
    /// ([`with_view_like_normals`]).
    pub fn register_views_to(&mut self, model: &PointCloud) -> Result<()> {
        let model = with_view_like_normals(model, self.config.normal_radius_m)?;
        self.known_model = Some(IcpTarget::new(&model, &self.config.icp_target)?);
        Ok(())
    }

    /// The fused model in the object frame, once it has points.
    pub fn model_cloud(&self) -> Option<PointCloud> {
        self.model.to_cloud()
    }

    /// The fused model's sample spacing (its voxel size), metres.
    pub fn model_spacing(&self) -> f64 {
        self.config.fusion.voxel_m
    }

    /// What the fused frames observed of the space around the object (object frame).
    pub fn observed_space(&self) -> Arc<DepthViewSpace> {
        self.space.clone()
    }

    /// What the fused model gained since the last call (for the planner's index).
    pub fn take_model_delta(&mut self) -> crate::cloud::CloudDelta {
        self.model.take_delta()
    }

    /// The object points of one frame in the world frame, its filtered depth and the camera
    /// pose they were placed with ([`object_view`]).
    pub fn object_view(&self, frame: &DepthFrame, robot: &RobotView) -> Result<ObjectView> {
        object_view(&self.config, (&self.robot_filter, &self.robot_surface), frame, robot, self.frames_seen)
    }

    /// Counts `frame` and segments its object view ([`Self::object_view`]); a frame with no
    /// object in it is the observation `Failed`.
    fn next_view(&mut self, frame: &DepthFrame, robot: &RobotView) -> Result<std::result::Result<ObjectView, Observation>> {
        self.frames_seen += 1;
        self.last_view = None;
        match self.object_view(frame, robot) {
            Ok(view) => {
                self.last_view = Some((view.points.clone(), view.camera_in_world));
                Ok(Ok(view))
            }
            Err(Error::InvalidCloud(why)) => Ok(Err(Observation::Failed(format!("no object in view: {why}")))),
            Err(e) => Err(e),
        }
    }

    /// The object points (world frame) segmented from the last observed frame, if it had any,
    /// and the camera pose they were placed with.
    pub fn last_view(&self) -> Option<(&PointCloud, &Pose)> {
        self.last_view.as_ref().map(|(points, camera)| (points, camera))
    }

    /// Observes `frame`. The first observation defines the model with the stated initial grasp
    /// `expected_object_in_fingertip` (or where it registers to a known model,
    /// [`Self::register_views_to`]); later ones register to the model (the known one when
    /// there is one: it holds the surface a turn brings into view, which the fused views have
    /// not seen yet) starting from each of `guesses` (object poses in F) and keep the best
    /// converged registration. A best fit far from any plausible motion gives way to a fit that
    /// explains the view nearly as well nearer the planned motion ([`least_surprising`]); with
    /// none, it is trusted only once a second look agrees ([`Observation::Unconfirmed`]).
    pub fn observe(
        &mut self,
        frame: &DepthFrame,
        robot: &RobotView,
        expected_object_in_fingertip: &Pose,
        guesses: &[Pose],
    ) -> Result<Observation> {
        let view = match self.next_view(frame, robot)? {
            Ok(view) => view,
            Err(failed) => return Ok(failed),
        };
        let Some(fused) = &self.target else {
            return self.first_view((frame, view), robot, expected_object_in_fingertip);
        };
        let cleared = match self.registration_points(&view.points, robot) {
            Ok(points) => points,
            Err(failed) => return Ok(failed),
        };
        let view_world = &cleared;
        let target = self.known_model.as_ref().unwrap_or(fused);
        // From each guess twice: coarse to fine, and the fine stage alone. After a turn part of
        // the view shows surface no frame has seen; the coarse stage pairs it with seen surface
        // centimetres away and can pull a right guess into a wrong fit that explains the view as
        // well (the glue bottle after a turn of 0.35 rad: 0.18 rad off, 368 inliers against the
        // right fit's 370). The fine stage alone keeps the right one among the candidates, and
        // of fits alike the one nearest the expected pose is chosen ([`most_plausible`]).
        let icp = &self.config.icp;
        let local = IcpConfig { coarse_stage: false, ..*icp };
        // A look that awaits confirmation registers from the estimate it awaits too: it then
        // says whether the view still allows that estimate, not only where its own guesses fall.
        let awaited = self.unconfirmed.as_ref().map(|u| u.object_in_fingertip);
        let expected_world = robot.fingertip_in_world * expected_object_in_fingertip;
        let (predicted, contact) = planar_grasp(expected_object_in_fingertip, &self.plane);
        let before = self.last_grasp.unwrap_or(predicted);
        let gate = self.config.motion_gate;
        let estimate_of = |r: &IcpResult| estimate_grasp(&r.target_from_source.inverse(), &robot.fingertip_in_world, &self.plane, r);
        let surprise = |r: &IcpResult| gate.distance_squared(&estimate_of(r), &predicted, &before);
        let mut results = Vec::with_capacity(2 * (guesses.len() + 1));
        for guess in guesses.iter().chain(awaited.as_ref()) {
            let guess_target = (robot.fingertip_in_world * guess).inverse();
            for config in [icp, &local] {
                let result = overlap_gate(&self.config, &self.space, view_world, self.register_grasp(view_world, target, &guess_target, config)?);
                if tracing::enabled!(tracing::Level::DEBUG) {
                    // The grasp, the gate and the seen overlap cost work the loop does not need.
                    let grasp = estimate_of(&result).grasp;
                    tracing::debug!(status = ?result.status, iterations = result.iterations, inlier_ratio = result.inlier_ratio, rmse = result.rmse, conditioning = result.conditioning, view = view_world.len(), coarse = config.coarse_stage, contact = ?(grasp.contact.x, grasp.contact.y), angle = grasp.angle, surprise = ?surprise(&result), seen = ?seen_overlap(&self.space, view_world, &result), "registration from a guess");
                }
                results.push(result);
            }
        }
        let plausible = |r: &IcpResult| surprise(r).is_some_and(|d2| d2 < gate.chi2);
        let mut chosen = most_plausible(&results, &expected_world);
        if !chosen.as_ref().is_some_and(plausible) {
            // Nothing near the expected poses explains the view plausibly: search the whole
            // plane around them too (the object may have jumped, or the fit found a wrong minimum).
            let found = relocalise(
                view_world,
                target,
                &expected_world.inverse(),
                (&self.plane.normal(), &contact),
                &self.config.icp,
                &self.config.relocalise,
            )?;
            for r in &found {
                tracing::debug!(status = ?r.status, inlier_ratio = r.inlier_ratio, rmse = r.rmse, "plane search: a refined cell");
            }
            results.extend(found.into_iter().map(|r| overlap_gate(&self.config, &self.space, view_world, r)));
            if results.iter().all(|r| r.inliers == 0) {
                return Ok(Observation::Lost(format!(
                    "none of the view's {} points lies on the object model at any pose the grasp can hold it in (the expected poses and a search of the sliding plane)",
                    view_world.len()
                )));
            }
            chosen = most_plausible(&results, &expected_world);
        }
        let Some(mut result) = chosen else {
            let why = results.iter().max_by(|a, b| a.inlier_ratio.total_cmp(&b.inlier_ratio)).map_or("no guess".into(), |r| refusal(&self.config, &self.space, &self.plane, r, view_world));
            return Ok(Observation::Failed(format!("registration not trusted ({why}), nor found by a search of the sliding plane")));
        };
        if !plausible(&result) {
            let seen = |r: &IcpResult| seen_overlap(&self.space, view_world, r);
            if let Some(alternative) = least_surprising(&results, &result, seen, surprise)
                && surprise(&alternative).is_some_and(|a| surprise(&result).is_none_or(|b| a < b))
            {
                let (best, kept) = (estimate_of(&result).grasp, estimate_of(&alternative).grasp);
                tracing::debug!(
                    "the view fits tightest at ({:+.4}, {:+.4}) m, {:+.3} rad, far from the planned motion, and nearly as well at ({:+.4}, {:+.4}) m, {:+.3} rad, nearer it: the view cannot tell them apart, the motion can",
                    best.contact.x, best.contact.y, best.angle, kept.contact.x, kept.contact.y, kept.angle
                );
                result = alternative;
            }
        }
        if !plausible(&result) {
            if let Some(unconfirmed) = self.await_confirmation(estimate_of(&result), &predicted) {
                return Ok(unconfirmed);
            }
        }
        self.unconfirmed = None;
        let result = self.fitted_to_free_space(view_world, robot, result);
        let object_in_world = result.target_from_source.inverse();
        self.fuse((frame, view), object_in_world, robot, Some(result))
    }

    /// The first view fused: at the stated grasp, or where it registers to the known model
    /// (the registration from the stated grasp and the best cells of a plane search around it,
    /// the most plausible of them kept, [`most_plausible`]). A view the known model does not
    /// register to is the observation `Failed`, with the best attempt's reason.
    fn first_view(
        &mut self,
        (frame, view): (&DepthFrame, ObjectView),
        robot: &RobotView,
        stated_object_in_fingertip: &Pose,
    ) -> Result<Observation> {
        let stated_world = robot.fingertip_in_world * stated_object_in_fingertip;
        let Some(known) = &self.known_model else {
            return self.fuse((frame, view), stated_world, robot, None);
        };
        let cleared = match self.registration_points(&view.points, robot) {
            Ok(points) => points,
            Err(failed) => return Ok(failed),
        };
        let view_world = &cleared;
        let (_, contact) = planar_grasp(stated_object_in_fingertip, &self.plane);
        let mut pool = vec![self.register_grasp(view_world, known, &stated_world.inverse(), &self.config.icp)?];
        let plane = (&self.plane.normal(), &contact);
        pool.extend(relocalise(view_world, known, &stated_world.inverse(), plane, &self.config.icp, &self.config.relocalise)?);
        let pool: Vec<IcpResult> = pool.into_iter().map(|r| overlap_gate(&self.config, &self.space, view_world, r)).collect();
        let Some(result) = most_plausible(&pool, &stated_world) else {
            let why = pool.iter().max_by(|a, b| a.inlier_ratio.total_cmp(&b.inlier_ratio)).map_or("no attempt".into(), |r| refusal(&self.config, &self.space, &self.plane, r, view_world));
            return Ok(Observation::Failed(format!(
                "the first view does not register to the known model ({why}), from the stated grasp nor by a search of the sliding plane"
            )));
        };
        self.fuse((frame, view), result.target_from_source.inverse(), robot, Some(result))
    }

    /// A registered grasp confident and far from any plausible motion is trusted only when a
    /// second look agrees with it ([`MotionGate::agree`]): `None` when the look before did,
    /// otherwise the observation that asks for the next look (the estimate is kept for it).
    fn await_confirmation(&mut self, estimate: GraspEstimate, predicted: &PlanarGrasp) -> Option<Observation> {
        if self.unconfirmed.take().is_some_and(|first| self.config.motion_gate.agree(&first, &estimate)) {
            return None;
        }
        let why = format!(
            "the registered grasp ({:+.4}, {:+.4}) m, {:+.3} rad is far from the planned motion's ({:+.4}, {:+.4}) m, {:+.3} rad: looking again to confirm it",
            estimate.grasp.contact.x, estimate.grasp.contact.y, estimate.grasp.angle, predicted.contact.x, predicted.contact.y, predicted.angle
        );
        self.unconfirmed = Some(estimate);
        Some(Observation::Unconfirmed(why))
    }

    /// The points of `view` a registration uses ([`clear_of_the_grippers`]), or the observation
    /// `Failed` that says none is.
    fn registration_points(&self, view: &PointCloud, robot: &RobotView) -> std::result::Result<PointCloud, Observation> {
        let clearance = self.config.finger_clearance_m;
        clear_of_the_grippers(view, robot, clearance)
            .ok_or_else(|| Observation::Failed(format!("every point of the view lies within {clearance} m of a gripper")))
    }

    /// Registers a view on the grasp's own freedoms (the slide and turn in the sliding plane);
    /// when that fits poorly (the grasp itself may have tilted about the fingertips), a 6-DoF
    /// refinement from it is kept if it fits clearly better.
    fn register_grasp(&self, view_world: &PointCloud, target: &IcpTarget, guess: &Pose, icp: &IcpConfig) -> Result<IcpResult> {
        let planar = register(view_world, target, guess, IcpMotion::Planar { normal: self.plane.normal() }, icp)?;
        if planar.status == IcpStatus::Converged && is_tight_fit(&planar) {
            return Ok(planar);
        }
        let free = register(view_world, target, &planar.target_from_source, IcpMotion::Free, icp)?;
        let clearly_better = free.status == IcpStatus::Converged
            && free.inlier_ratio >= planar.inlier_ratio
            && (planar.status != IcpStatus::Converged || free.rmse < TILTED_FIT * planar.rmse);
        Ok(if clearly_better { free } else { planar })
    }

    /// `result`, refined when it puts part of the view where earlier frames saw through
    /// ([`fit_to_free_space`]; the registration's other figures are its own).
    fn fitted_to_free_space(&self, view_world: &PointCloud, robot: &RobotView, result: IcpResult) -> IcpResult {
        let Some(target) = self.known_model.as_ref().or(self.target.as_ref()) else {
            return result;
        };
        let object_in_fingertip = robot.fingertip_in_world.inverse() * result.target_from_source.inverse();
        let (_, contact) = planar_grasp(&object_in_fingertip, &self.plane);
        let plane = (&self.plane.normal(), &contact);
        let space = self.space.as_ref();
        match fit_to_free_space(view_world, target, space, &result.target_from_source, plane, &self.config.icp, &self.config.free_space_fit) {
            Some(fit) => {
                tracing::debug!(seen_through = ?fit.seen_through, evaluations = fit.evaluations, "registration refined against the observed free space");
                IcpResult { target_from_source: fit.target_from_source, ..result }
            }
            None => result,
        }
    }

    /// Observes `frame` after the loop moved the object with the grasp untouched (a look from
    /// another view): nothing pushed the object, so it sits where `held` (the estimate before the
    /// move) says, at the new fingertip pose (forward kinematics); the view is fused there and
    /// the estimate keeps `held`'s uncertainty. Registering instead would have to match a view
    /// that shows what the model has not seen yet, the very reason to look.
    pub fn observe_held(&mut self, frame: &DepthFrame, robot: &RobotView, held: &GraspEstimate) -> Result<Observation> {
        let view = match self.next_view(frame, robot)? {
            Ok(view) => view,
            Err(failed) => return Ok(failed),
        };
        let object_in_world = robot.fingertip_in_world * held.object_in_fingertip;
        Ok(match self.fuse((frame, view), object_in_world, robot, None)? {
            Observation::Estimated(estimate) => Observation::Estimated(Estimate {
                grasp: GraspEstimate {
                    position_sigma_m: held.position_sigma_m,
                    angle_sigma_rad: held.angle_sigma_rad,
                    covariance: held.covariance,
                    ..estimate.grasp
                },
                ..estimate
            }),
            other => other,
        })
    }

    /// Fuses a trusted view into the model, and its frame (with its filtered depth) into the
    /// observed space.
    fn fuse(
        &mut self,
        (frame, view): (&DepthFrame, ObjectView),
        object_in_world: Pose,
        robot: &RobotView,
        registration: Option<IcpResult>,
    ) -> Result<Observation> {
        let view_world = &view.points;
        let view_object = view_world.transformed(&object_in_world.inverse());
        self.model.integrate(&view_object)?;
        let model = self.model.to_cloud().ok_or_else(|| Error::InvalidCloud("the fused model is empty".into()))?;
        self.target = Some(IcpTarget::new(&model, &self.config.icp_target)?);
        let exact = exact_registration(view_world.len());
        let grasp = estimate_grasp(&object_in_world, &robot.fingertip_in_world, &self.plane, registration.as_ref().unwrap_or(&exact));
        let grasp = match registration {
            Some(_) => grasp,
            // The first view defines the model at the known initial grasp: no registration error
            // (a held view keeps the uncertainty it had, [`Self::observe_held`]).
            None => GraspEstimate { position_sigma_m: 0.0, angle_sigma_rad: 0.0, ..grasp },
        };
        let nearest = model
            .points()
            .iter()
            .map(|p| (p - grasp.contact_object).norm())
            .fold(f64::INFINITY, f64::min);
        if registration.is_some() && nearest > self.config.lost_distance_m {
            return Ok(Observation::Lost(format!("the contact is {nearest:.3} m from the object model")));
        }
        let world_to_object = object_in_world.inverse();
        let bodies = robot.bodies.iter().map(|b| RobotBody { shape: b.shape.clone(), pose: world_to_object * b.pose }).collect();
        let hidden = HiddenBodies { bodies, margin_m: self.config.robot_margin_m };
        Arc::make_mut(&mut self.space).add_view(view.depth, frame.intrinsics, world_to_object * view.camera_in_world, hidden);
        self.last_grasp = Some(grasp.grasp);
        Ok(Observation::Estimated(Estimate { grasp, object_in_world, registration, model_points: model.len() }))
    }
}

/// A 6-DoF refinement replaces a converged planar fit only with an RMSE below this fraction of it.
const TILTED_FIT: f64 = 0.7;

/// The registration of the first view, which is exact by definition (it defines the model).
pub(super) fn exact_registration(points: usize) -> IcpResult {
    IcpResult {
        target_from_source: Pose::identity(),
        converged: true,
        status: IcpStatus::Converged,
        iterations: 0,
        inliers: points,
        inlier_ratio: 1.0,
        rmse: 0.0,
        conditioning: 1.0,
        span_m: 1.0,
        centroid: nalgebra::Point3::origin(),
        covariance: Some(nalgebra::Matrix6::zeros()),
        weakest_motion: None,
    }
}
