//! The Rerun recording of a session (`--rrd`, `--spawn`, `--connect`): one entity tree under
//! `world/` (right-handed, z up) with the robot (its URDF meshes posed at every recorded joint
//! state, and its kinematic chain), the camera and its depth image, the object
//! model, each frame's cloud, the plan as the paper draws it, the estimated and true grasps;
//! per-step scalars under `metrics/` and the loop's decisions under `log/`. Timelines: `step`
//! (the cycle) and `time` (the session clock).

use super::events::{GraspRecord, RobotState, SessionInfo, SessionOutcome, StepRecord};
use super::rerun_robot::{robot_drawing, MeshPart, BODY_PART, CHAIN_ENTITY, MOVING_PARTS};
use super::rerun_scene::{
    f32_pose, f32x3, goal_marker, grasp_marker, object_in_world, plan_drawing, GraspMarker, ESTIMATE_CYAN, FINGER_BLUE,
    GOAL_GREEN, PATH_RED, PUSH_ORANGE, TRUTH_MAGENTA,
};
use super::{rrd_replay_fields, Recorder};
use crate::cloud::PointCloud;
use crate::control::DualArmModel;
use crate::geometry::Pose;
use crate::perception::{back_project, DepthFrame};
use crate::scenario::Scenario;
use crate::session::Task;
use crate::{Error, Result};
use rerun::{
    Arrows3D, AsComponents, Clear, DepthImage, InstancePoses3D, LineStrips3D, Mesh3D, Pinhole, Points3D, RecordingStream,
    RecordingStreamBuilder, Scalars, TextDocument, TextLog, Transform3D, ViewCoordinates,
};
use std::path::PathBuf;

/// The application id every inhand recording carries.
pub const RERUN_APPLICATION_ID: &str = "inhand";
/// Radius of the drawn kinematic chain, metres (thin: the meshes are the robot).
const CHAIN_RADIUS: f32 = 0.004;
/// Colour of the kinematic chain.
const CHAIN_COLOR: [u8; 4] = [70, 70, 80, 255];
/// Every how many pixels (each way) a frame's cloud keeps a point.
const FRAME_CLOUD_STRIDE: usize = 3;
/// Points of the object model drawn at most.
const MODEL_POINTS_DRAWN: usize = 20_000;

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RerunSink {
    /// Save to an `.rrd` file.
    File(PathBuf),
    /// Start a viewer (`rerun` on the PATH) and stream to it.
    Spawn,
    /// Stream to a running viewer at this gRPC URL (`rerun+http://127.0.0.1:9876/proxy`).
    Connect(String),
}

impl RerunSink {
    fn describe(&self) -> PathBuf {
        match self {
            RerunSink::File(path) => path.clone(),
            RerunSink::Spawn => PathBuf::from("rerun viewer (spawned)"),
            RerunSink::Connect(url) => PathBuf::from(url),
        }
    }
}

/// The task geometry a recording draws plans and the goal with (from the session's scenario).
#[derive(Debug)]
struct Scene {
    task: Task,
}

/// A [`Recorder`] writing the session to Rerun.
pub struct RerunRecorder {
    sink: PathBuf,
    stream: Option<RecordingStream>,
    model: DualArmModel,
    scene: Option<Scene>,
    /// The latest fingertip frame F in the world, to place the object of a step's grasps.
    fingertip_in_world: Option<Pose>,
    step: usize,
    pushes_executed: usize,
}

impl std::fmt::Debug for RerunRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RerunRecorder({})", self.sink.display())
    }
}

impl RerunRecorder {
    /// A recorder streaming to `sink` (a file is created now, so that a bad path fails early).
    pub fn create(sink: &RerunSink) -> Result<Self> {
        let builder = RecordingStreamBuilder::new(RERUN_APPLICATION_ID).with_blueprint(super::rerun_layout::session_blueprint());
        let stream = match sink {
            RerunSink::File(path) => builder.save(path),
            RerunSink::Spawn => builder.spawn(),
            RerunSink::Connect(url) => builder.connect_grpc_opts(url.clone()),
        };
        let stream = stream.map_err(|e| Error::file(sink.describe(), format!("cannot start the Rerun recording: {e}")))?;
        Ok(Self {
            sink: sink.describe(),
            stream: Some(stream),
            model: DualArmModel::yumi(),
            scene: None,
            fingertip_in_world: None,
            step: 0,
            pushes_executed: 0,
        })
    }

    fn stream(&self) -> Result<&RecordingStream> {
        self.stream.as_ref().ok_or_else(|| Error::file(&self.sink, "Rerun recording already finished"))
    }

    /// Writes everything logged so far to the sink.
    fn flush(&self) -> Result<()> {
        let flushed = self.stream()?.flush_blocking();
        flushed.map_err(|e| Error::file(&self.sink, format!("cannot write the Rerun recording: {e}")))
    }

    fn log(&self, entity: &str, archetype: &impl AsComponents) -> Result<()> {
        self.stream()?.log(entity, archetype).map_err(|e| Error::file(&self.sink, format!("cannot log {entity}: {e}")))
    }

    fn log_static(&self, entity: &str, archetype: &impl AsComponents) -> Result<()> {
        let result = self.stream()?.log_static(entity, archetype);
        result.map_err(|e| Error::file(&self.sink, format!("cannot log {entity}: {e}")))
    }

    fn set_time(&self, step: usize, time: f64) -> Result<()> {
        let stream = self.stream()?;
        stream.set_time_sequence("step", step as i64);
        stream.set_duration_secs("time", time.max(0.0));
        Ok(())
    }

    fn scalar(&self, name: &str, value: f64) -> Result<()> {
        if value.is_finite() { self.log(&format!("metrics/{name}"), &Scalars::single(value)) } else { Ok(()) }
    }

    /// A grasp as an arrow from its contact along the finger; the entity path names it (labels in
    /// the 3-D view would hide the object).
    fn log_marker(&self, entity: &str, marker: &GraspMarker, color: [u8; 4]) -> Result<()> {
        let arrows = Arrows3D::from_vectors([marker.finger]).with_origins([marker.contact]).with_colors([color]).with_radii([0.0015]);
        self.log(entity, &arrows)
    }

    fn log_grasps(&self, record: &StepRecord, fingertip: &Pose, scene: &Scene) -> Result<()> {
        let plane = &scene.task.plane;
        if let Some(estimate) = &record.estimate {
            self.log_marker("world/grasp/estimate", &grasp_marker(plane, fingertip, &estimate.grasp), ESTIMATE_CYAN)?;
            let object = object_in_world(fingertip, &estimate.grasp);
            let goal = &scene.task.goal;
            let goal = goal_marker(plane, &object, [goal.contact.x, goal.contact.y], goal.angle);
            self.log_marker("world/goal", &goal, GOAL_GREEN)?;
            if let Some(plan) = &record.plan {
                let drawing = plan_drawing(plane, &object, plan);
                self.log("world/plan/path", &LineStrips3D::new([drawing.path]).with_colors([PATH_RED]).with_radii([0.001]))?;
                let fingers = Arrows3D::from_vectors(drawing.fingers.iter().map(|m| m.finger))
                    .with_origins(drawing.fingers.iter().map(|m| m.contact))
                    .with_colors([FINGER_BLUE])
                    .with_radii([0.0008]);
                self.log("world/plan/fingers", &fingers)?;
                let pushes = Arrows3D::from_vectors(drawing.pushes.iter().map(|p| p.1))
                    .with_origins(drawing.pushes.iter().map(|p| p.0))
                    .with_colors([PUSH_ORANGE])
                    .with_radii([0.0012]);
                self.log("world/plan/pushes", &pushes)?;
            } else {
                self.log("world/plan", &Clear::recursive())?;
            }
        }
        if let Some(truth) = &record.truth {
            self.log_marker("world/grasp/truth", &grasp_marker(plane, fingertip, truth), TRUTH_MAGENTA)?;
        }
        Ok(())
    }

    /// Each robot mesh once, static at its entity (a moving part's instances are posed by every
    /// robot state).
    fn log_robot_meshes(&self) -> Result<()> {
        for part in std::iter::once(&BODY_PART).chain(&MOVING_PARTS) {
            let MeshPart { entity, kind, color } = part;
            let mesh = kind.mesh().read()?;
            let drawn = Mesh3D::new(mesh.positions)
                .with_triangle_indices(mesh.triangles)
                .with_vertex_normals(mesh.normals)
                .with_albedo_factor(*color);
            self.log_static(entity, &drawn)?;
        }
        Ok(())
    }

    fn log_metrics(&self, record: &StepRecord, scene: Option<&Scene>) -> Result<()> {
        let plane_grasp = |g: &GraspRecord| crate::geometry::PlanarGrasp::new(g.contact.into(), g.angle);
        if let (Some(truth), Some(scene)) = (&record.truth, scene) {
            let (position, angle) = scene.task.errors(&plane_grasp(truth));
            self.scalar("position_error_mm", position * 1e3)?;
            self.scalar("angle_error_rad", angle)?;
        }
        if let Some(estimate) = &record.estimate {
            if let Some(icp) = &estimate.icp {
                self.scalar("icp_rmse_mm", icp.rmse * 1e3)?;
                self.scalar("icp_inlier_ratio", icp.inlier_ratio)?;
            }
            if let Some(truth) = &record.truth {
                let (e, t) = (plane_grasp(&estimate.grasp), plane_grasp(truth));
                self.scalar("estimate_error_mm", (e.contact - t.contact).norm() * 1e3)?;
                self.scalar("estimate_error_rad", crate::geometry::wrap_angle(e.angle - t.angle).abs())?;
            }
            self.scalar("model_points", estimate.model_points as f64)?;
        }
        if let Some(plan) = &record.plan {
            self.scalar("pushes_planned", plan.pushes.len() as f64)?;
        }
        self.scalar("pushes_executed", self.pushes_executed as f64)
    }
}

impl Recorder for RerunRecorder {
    fn start(&mut self, info: &SessionInfo) -> Result<()> {
        let stream = self.stream()?;
        stream.set_time_sequence("step", 0);
        stream.set_duration_secs("time", 0.0);
        self.log_static("world", &ViewCoordinates::RIGHT_HAND_Z_UP())?;
        self.log_robot_meshes()?;
        let summary = format!(
            "# {}\n\nseed {}, {} loop, at most {} pushes, inhand {}\n\n```toml\n{}\n```\n",
            info.scenario_name,
            info.seed,
            if info.open_loop { "open" } else { "closed" },
            info.max_pushes,
            info.version,
            info.scenario_toml
        );
        let fields = rrd_replay_fields::session_fields(info)?;
        self.log_static(rrd_replay_fields::SESSION_ENTITY, &[&TextDocument::from_markdown(summary) as &dyn AsComponents, &fields])?;
        let scenario = Scenario::parse(&info.scenario_toml, std::path::Path::new(&info.scenario_path));
        match scenario.and_then(|s| Task::from_scenario(&s)) {
            Ok(task) => self.scene = Some(Scene { task }),
            Err(e) => tracing::warn!("the Rerun recording will not draw plans: {e}"),
        }
        // The session's parameters go to the file first, so that any cut-off prefix replays.
        self.flush()
    }

    fn robot_state(&mut self, state: &RobotState) -> Result<()> {
        self.fingertip_in_world = Some(Pose::from(&state.fingertip_in_world));
        self.set_time(self.step, state.time)?;
        self.log(rrd_replay_fields::ROBOT_ENTITY, &rrd_replay_fields::robot_fields(state)?)?;
        let Some(drawing) = robot_drawing(&self.model, state) else { return Ok(()) };
        self.log(CHAIN_ENTITY, &LineStrips3D::new(drawing.chain).with_radii([CHAIN_RADIUS]).with_colors([CHAIN_COLOR]))?;
        for (part, poses) in MOVING_PARTS.iter().zip(&drawing.instances) {
            let instances = InstancePoses3D::new()
                .with_translations(poses.iter().map(|p| p.0))
                .with_quaternions(poses.iter().map(|p| rerun::Quaternion::from_xyzw(p.1)));
            self.log(part.entity, &instances)?;
        }
        let (pusher, _) = f32_pose(&Pose::from(&state.pusher_in_world));
        self.log("world/robot/pusher_tip", &Points3D::new([pusher]).with_radii([0.003]).with_colors([PUSH_ORANGE]))?;
        let (f, _) = f32_pose(&Pose::from(&state.fingertip_in_world));
        self.log("world/robot/fingertip", &Points3D::new([f]).with_radii([0.003]).with_colors([FINGER_BLUE]))
    }

    fn depth_frame(&mut self, step: usize, frame: &DepthFrame) -> Result<()> {
        self.step = step;
        self.set_time(step, frame.timestamp)?;
        let k = &frame.intrinsics;
        let (t, q) = f32_pose(&frame.camera_in_world);
        self.log("world/camera", &Transform3D::from_translation_rotation(t, rerun::Quaternion::from_xyzw(q)))?;
        let pinhole = Pinhole::from_focal_length_and_resolution([k.fx as f32, k.fy as f32], [k.width as f32, k.height as f32])
            .with_principal_point([k.cx as f32, k.cy as f32]);
        let bytes: Vec<u8> = frame.depth.iter().flat_map(|d| d.to_le_bytes()).collect();
        let meter = (1.0 / k.depth_scale) as f32;
        let image = DepthImage::from_gray16(bytes, [k.width, k.height]).with_meter(meter);
        let fields = rrd_replay_fields::frame_fields(step, frame);
        self.log(rrd_replay_fields::DEPTH_ENTITY, &[&pinhole as &dyn AsComponents, &image, &fields])?;
        let (w, h) = (k.width as usize, k.height as usize);
        let keep: Vec<bool> = (0..w * h).map(|i| (i % w) % FRAME_CLOUD_STRIDE == 0 && (i / w) % FRAME_CLOUD_STRIDE == 0).collect();
        if let Some(cloud) = back_project(frame, &frame.depth, Some(&keep))? {
            let points = cloud.points().iter().map(f32x3);
            self.log("world/camera/cloud", &Points3D::new(points).with_radii([0.001]).with_colors([[150, 150, 150, 255]]))?;
        }
        Ok(())
    }

    fn object_model(&mut self, step: usize, time: f64, model_object: &PointCloud, object_in_world: &Pose) -> Result<()> {
        self.step = step;
        self.set_time(step, time)?;
        let (t, q) = f32_pose(object_in_world);
        self.log("world/object", &Transform3D::from_translation_rotation(t, rerun::Quaternion::from_xyzw(q)))?;
        let every = model_object.len().div_ceil(MODEL_POINTS_DRAWN).max(1);
        let points = model_object.points().iter().step_by(every).map(f32x3);
        self.log("world/object/model", &Points3D::new(points).with_radii([0.0012]).with_colors([[230, 200, 60, 255]]))
    }

    fn step(&mut self, record: &StepRecord) -> Result<()> {
        self.step = record.step;
        self.set_time(record.step, record.time)?;
        if let Some(push) = &record.push {
            self.pushes_executed += usize::from(push.executed);
        }
        if let (Some(fingertip), Some(scene)) = (self.fingertip_in_world, self.scene.as_ref()) {
            self.log_grasps(record, &fingertip, scene)?;
        }
        self.log_metrics(record, self.scene.as_ref())?;
        self.log(rrd_replay_fields::STEPS_ENTITY, &rrd_replay_fields::step_fields(record)?)?;
        let pushed = record.push.as_ref().map_or(String::new(), |p| {
            format!("; push {} ({}){}", p.plan_index + 1, p.push.kind, if p.executed { "" } else { " not reachable" })
        });
        let planned = record.plan.as_ref().map_or(String::new(), |p| format!("; {} push(es) planned", p.pushes.len()));
        self.log("log/decisions", &TextLog::new(format!("step {}: {}{planned}{pushed}", record.step, record.decision)))?;
        // Each completed cycle goes to the file before the next starts: the file stays in step
        // order (the batcher would otherwise group a fast session by entity), and a killed
        // session keeps every cycle it completed.
        self.flush()
    }

    fn finish(&mut self, outcome: &SessionOutcome) -> Result<()> {
        if self.stream.is_none() {
            return Ok(());
        }
        let text = format!(
            "{} ({}): {} push(es), {} re-plan(s), true grasp {:.1} mm and {:.3} rad from the goal",
            outcome.verdict.as_str(),
            if outcome.success { "success" } else { "not reached" },
            outcome.pushes_executed,
            outcome.replans,
            outcome.position_error_m * 1e3,
            outcome.angle_error_rad
        );
        self.log("log/decisions", &TextLog::new(text))?;
        self.log(rrd_replay_fields::OUTCOME_ENTITY, &rrd_replay_fields::outcome_fields(outcome)?)?;
        let stream = self.stream.take().ok_or_else(|| Error::file(&self.sink, "Rerun recording already finished"))?;
        let flushed = stream.flush_blocking();
        drop(stream);
        flushed.map_err(|e| Error::file(&self.sink, format!("cannot finish the Rerun recording: {e}")))
    }
}
