//! The depth camera: a pinhole (Kinect v2 by default, section V) rendering the world by ray
//! casting with parry — the object mesh through its BVH, the grippers' boxes, the table plane —
//! in parallel over rows, then the noise model of [`DepthNoise`].

use super::artefacts::KinectArtefacts;
use super::calibration::CalibrationError;
use super::gripper::SurfaceLabel;
use super::noise::{row_rng, DepthNoise};
use super::robot_surfaces::RobotSurface;
use super::world::World;
use crate::geometry::Pose;
use crate::perception::raster::{clip_near, rasterise, PixelRect};
use crate::perception::{CameraIntrinsics, DepthFrame};
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use parry3d_f64::query::{Ray, RayCast, RayIntersection};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::shape::{HalfSpace, Shape};
use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The `[camera]` table. By default the camera sits above the robot's body and looks down at the
/// grasp (the grasping fingertip's contact) from `eye_offset` — about 0.8 m away, tilted about
/// 30° from the vertical towards the robot, like the Kinect mounted on top of the robot in the
/// paper — with the image's downward direction along `image_down` (−x of the world: towards the
/// robot). The tilt shows the sides of flat objects too; a camera looking straight down sees a
/// box's top only, which leaves ICP blind to slides in the plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Intrinsics; default Kinect v2 (512×424, f = 365 px, millimetres).
    pub intrinsics: CameraIntrinsics,
    /// The camera's position in the world, metres; default `target + eye_offset`.
    pub eye: Option<[f64; 3]>,
    /// The world point the optical axis goes through; default the grasp contact.
    pub target: Option<[f64; 3]>,
    /// The default eye relative to the target, world axes, metres.
    pub eye_offset: [f64; 3],
    /// World direction that appears downwards in the image (must not be along the view).
    pub image_down: [f64; 3],
    /// The noise model.
    pub noise: DepthNoise,
    /// The time-of-flight artefacts: flying pixels, multipath, temporal jitter; by default the
    /// Kinect v2 values of [`KinectArtefacts::default`] (a `[camera.artefacts]` table with every
    /// value 0 turns them off).
    pub artefacts: KinectArtefacts,
    /// How far the true camera sits from its calibrated pose (the one perception is told),
    /// metres, in a direction drawn from the seed. Default 0.002, as after a good hand-eye
    /// calibration.
    pub calibration_error_m: f64,
    /// How far the true camera is turned from its calibrated orientation, degrees (default 0.3,
    /// as after a good calibration).
    pub calibration_error_deg: f64,
    /// Whether the camera sees the arms' links and the robot's body beside the two grippers
    /// (default `true`, the lab as it is; `false` leaves only the grippers in view, the lab
    /// `inhand eval --lab ideal` compares against).
    pub render_arms: bool,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            intrinsics: CameraIntrinsics::kinect_v2(),
            eye: None,
            target: None,
            eye_offset: [-0.35, -0.25, 0.68],
            image_down: [-1.0, 0.0, 0.0],
            noise: DepthNoise::default(),
            artefacts: KinectArtefacts::default(),
            calibration_error_m: 0.002,
            calibration_error_deg: 0.3,
            render_arms: true,
        }
    }
}

impl CameraConfig {
    /// The optical frame (x right, y down, z forward) in the world for a world whose grasp
    /// contact is at `grasp_in_world`.
    pub fn camera_in_world(&self, grasp_in_world: &Point3<f64>) -> Result<Pose> {
        let target = self.target.map_or(*grasp_in_world, Point3::from);
        let eye = self.eye.map_or(target + Vector3::from(self.eye_offset), Point3::from);
        let view = target - eye;
        let down = Vector3::from(self.image_down);
        let finite = view.iter().chain(down.iter()).all(|c| c.is_finite());
        if !finite || view.norm() < 1e-9 || down.cross(&view).norm() < 1e-9 * view.norm() * down.norm() {
            return Err(Error::InvalidConfig(format!(
                "camera: eye {eye}, target {target} and image_down {down:?} do not define a view"
            )));
        }
        Ok(Pose::face_towards(&eye, &target, &down))
    }
}

/// A rendered frame and, per pixel, what its ray hit (given even where the reading was dropped,
/// so it serves as a ground-truth mask).
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedFrame {
    /// The depth frame.
    pub frame: DepthFrame,
    /// Row-major labels, one per pixel.
    pub labels: Vec<SurfaceLabel>,
}

/// A depth camera placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthCamera {
    intrinsics: CameraIntrinsics,
    /// The pose it renders from (the truth).
    camera_in_world: Pose,
    /// The calibrated pose its frames report (what perception is told).
    reported_in_world: Pose,
    noise: DepthNoise,
    artefacts: KinectArtefacts,
    seed: u64,
}

/// Mixed into the seed for the artefacts' draws, so that they leave the noise's stream as it is.
const ARTEFACT_STREAM: u64 = 0xa27e_fac7_0000_0001;

/// What one ray hit before the noise model: depth along the optical axis, |cos| of the
/// incidence angle, and the label.
#[derive(Debug, Clone, Copy)]
struct Hit {
    depth: f64,
    cos_incidence: f64,
    label: SurfaceLabel,
}

const NO_HIT: Hit = Hit { depth: f64::INFINITY, cos_incidence: 0.0, label: SurfaceLabel::None };

impl DepthCamera {
    /// The camera of `config` for `world` (its calibrated pose looks at the world's grasp; the
    /// true one is off by the calibration error); the noise and the error's directions are
    /// seeded with the world's seed.
    pub fn new(config: &CameraConfig, world: &World) -> Result<Self> {
        let grasp_in_world = world.fingertip_in_world() * Point3::origin();
        let calibrated = config.camera_in_world(&grasp_in_world)?;
        let error = CalibrationError { translation_m: config.calibration_error_m, rotation_deg: config.calibration_error_deg };
        error.validate()?;
        let seed = world.config().seed;
        let mut camera = Self::with_pose(config.intrinsics, error.true_pose(&calibrated, seed), config.noise.clone(), seed)?
            .with_artefacts(config.artefacts.clone())?;
        camera.reported_in_world = calibrated;
        Ok(camera)
    }

    /// The same camera with the time-of-flight `artefacts` (a camera starts without them).
    pub fn with_artefacts(mut self, artefacts: KinectArtefacts) -> Result<Self> {
        artefacts.validate()?;
        self.artefacts = artefacts;
        Ok(self)
    }

    /// A perfectly calibrated camera at an explicit pose, without time-of-flight artefacts.
    pub fn with_pose(intrinsics: CameraIntrinsics, camera_in_world: Pose, noise: DepthNoise, seed: u64) -> Result<Self> {
        intrinsics.validate()?;
        noise.validate()?;
        Ok(Self { intrinsics, camera_in_world, reported_in_world: camera_in_world, noise, artefacts: KinectArtefacts::none(), seed })
    }

    /// The optical frame in the world: where the camera truly is.
    pub fn camera_in_world(&self) -> Pose {
        self.camera_in_world
    }

    /// The calibrated optical frame its frames report.
    pub fn reported_in_world(&self) -> Pose {
        self.reported_in_world
    }

    /// The intrinsics.
    pub fn intrinsics(&self) -> CameraIntrinsics {
        self.intrinsics
    }

    /// Renders frame number `frame_index` (which, with the seed, fixes the noise) of `world`,
    /// its grippers as the world's boxes (a world without a robot around them).
    pub fn render(&self, world: &World, frame_index: u64, timestamp: f64) -> Result<RenderedFrame> {
        self.render_with(world, None, frame_index, timestamp)
    }

    /// [`Self::render`] of the lab: the robot's own meshes (`robot`, every link of both arms, the
    /// body and both grippers) in place of the world's gripper boxes.
    pub fn render_lab(&self, world: &World, robot: &[RobotSurface], frame_index: u64, timestamp: f64) -> Result<RenderedFrame> {
        self.render_with(world, Some(robot), frame_index, timestamp)
    }

    fn render_with(&self, world: &World, robot: Option<&[RobotSurface]>, frame_index: u64, timestamp: f64) -> Result<RenderedFrame> {
        let hits = self.cast_rays(world, robot);
        let width = self.intrinsics.width as usize;
        let true_depth: Vec<f64> = hits.iter().map(|h| h.depth).collect();
        let artefacts = Artefacts {
            multipath: self.artefacts.multipath_bias(&true_depth, width),
            frame_offset: self.artefacts.frame_offset(&mut row_rng(self.seed ^ ARTEFACT_STREAM, frame_index, u32::MAX)),
        };
        let mut depth = vec![0u16; hits.len()];
        depth.par_chunks_mut(width).enumerate().for_each(|(row, out)| {
            let mut rng = row_rng(self.seed, frame_index, row as u32);
            let mut artefact_rng = row_rng(self.seed ^ ARTEFACT_STREAM, frame_index, row as u32);
            for (col, value) in out.iter_mut().enumerate() {
                *value = self.reading(&hits, &artefacts, row, col, (&mut rng, &mut artefact_rng));
            }
        });
        let labels = hits.iter().map(|h| h.label).collect();
        let frame = DepthFrame::new(depth, self.intrinsics, self.reported_in_world, timestamp)?;
        Ok(RenderedFrame { frame, labels })
    }

    /// The raw depth units of one pixel after the noise model and the artefacts (0 = no
    /// reading). The noise draw happens for every pixel so that a dropout does not shift the
    /// stream of its neighbours; the artefacts draw from a stream of their own.
    fn reading(&self, hits: &[Hit], artefacts: &Artefacts, row: usize, col: usize, (rng, artefact_rng): (&mut impl Rng, &mut impl Rng)) -> u16 {
        let width = self.intrinsics.width as usize;
        let height = self.intrinsics.height as usize;
        let index = row * width + col;
        let hit = hits[index];
        let gaussian: f64 = rng.sample(StandardNormal);
        let jump = self.noise.discontinuity_jump;
        let neighbours = [
            (row > 0).then(|| row * width + col - width),
            (row + 1 < height).then(|| row * width + col + width),
            (col > 0).then(|| row * width + col - 1),
            (col + 1 < width).then(|| row * width + col + 1),
        ];
        let continuous = |i: usize| (hits[i].depth - hit.depth).abs() <= jump;
        let across = neighbours.into_iter().flatten().filter(|&i| !continuous(i)).map(|i| hits[i].depth);
        let farthest_across = across.clone().filter(|z| z.is_finite()).max_by(|a, b| (a - hit.depth).abs().total_cmp(&(b - hit.depth).abs()));
        let at_edge = across.count() > 0;
        if !self.noise.in_range(hit.depth) || !self.noise.readable_at_incidence(hit.cos_incidence) {
            return 0;
        }
        let surface = if at_edge {
            match self.artefacts.flying_depth(hit.depth, farthest_across.unwrap_or(f64::INFINITY), artefact_rng) {
                Some(mixed) => mixed,
                None => return 0,
            }
        } else {
            hit.depth + artefacts.multipath.get(index).copied().unwrap_or(0.0)
        };
        let noisy = surface + artefacts.frame_offset + self.noise.sigma(surface) * gaussian;
        let units = (noisy / self.intrinsics.depth_scale).round();
        if units >= 1.0 && units <= f64::from(u16::MAX) { units as u16 } else { 0 }
    }

    /// The noiseless hit of every pixel's ray, row-major: the object, the table, and the robot's
    /// meshes or, without them, the world's gripper boxes. Each body is only cast against by the
    /// pixels of its projected bounding box; the robot is rasterised ([`Self::draw_robot`]).
    fn cast_rays(&self, world: &World, robot: Option<&[RobotSurface]>) -> Vec<Hit> {
        let world_in_camera = self.camera_in_world.inverse();
        let boxes = if robot.is_some() { Vec::new() } else { world.gripper_boxes() };
        let mut bodies: Vec<(&dyn Shape, Pose, SurfaceLabel)> =
            vec![(world.object().mesh() as &dyn Shape, world_in_camera * world.object_in_world(), SurfaceLabel::Object)];
        bodies.extend(boxes.iter().map(|b| (&b.shape as &dyn Shape, world_in_camera * b.box_in_world, b.label)));
        let visible: Vec<_> = bodies
            .iter()
            .filter_map(|(shape, pose, label)| {
                self.pixel_bounds(&shape.compute_aabb(pose)).map(|bounds| (*shape, *pose, *label, bounds))
            })
            .collect();
        let table = HalfSpace::new(Vector3::z_axis());
        let table_in_camera = world_in_camera * Pose::translation(0.0, 0.0, world.table_height());
        let max_depth = self.noise.max_range * 1.01;
        let k = &self.intrinsics;
        let mut hits = vec![NO_HIT; k.width as usize * k.height as usize];
        hits.par_chunks_mut(k.width as usize).enumerate().for_each(|(row, out)| {
            for (col, hit) in out.iter_mut().enumerate() {
                // Direction with unit z: the time of impact is the depth along the optical axis.
                let direction = Vector3::new((col as f64 - k.cx) / k.fx, (row as f64 - k.cy) / k.fy, 1.0);
                let ray = Ray::new(Point3::origin(), direction);
                let mut best: (f64, Option<(Vector3<f64>, SurfaceLabel)>) = (max_depth, None);
                let mut consider = |found: Option<RayIntersection>, label| {
                    if let Some(found) = found.filter(|f| f.time_of_impact < best.0) {
                        best = (found.time_of_impact, Some((found.normal, label)));
                    }
                };
                for (shape, pose, label, bounds) in &visible {
                    if bounds.contains(col, row) {
                        consider(shape.cast_ray_and_get_normal(pose, &ray, max_depth, true), *label);
                    }
                }
                consider(table.cast_ray_and_get_normal(&table_in_camera, &ray, max_depth, true), SurfaceLabel::Table);
                if let (depth, Some((normal, label))) = best {
                    let cos_incidence = normal.dot(&direction).abs() / direction.norm();
                    *hit = Hit { depth, cos_incidence, label };
                }
            }
        });
        if let Some(robot) = robot {
            self.draw_robot(robot, max_depth, &mut hits);
        }
        hits
    }

    /// Draws the robot's meshes over the hits where they are nearer: each triangle rasterised
    /// (the same depth as a ray would find, at the pixel centres; ray casting the ~60,000
    /// triangles of both arms over a third of the image took seconds a frame).
    fn draw_robot(&self, robot: &[RobotSurface], max_depth: f64, hits: &mut [Hit]) {
        let world_in_camera = self.camera_in_world.inverse();
        let k = &self.intrinsics;
        let (image, width) = (PixelRect::image(k), k.width as usize);
        let mut vertices = Vec::new();
        for part in robot {
            let to_camera = world_in_camera * part.pose_in_world;
            vertices.clear();
            vertices.extend(part.mesh.vertices().iter().map(|v| to_camera * v));
            for triangle in part.mesh.indices() {
                let corners = triangle.map(|i| vertices[i as usize]);
                let Some(normal) = (corners[1] - corners[0]).cross(&(corners[2] - corners[0])).try_normalize(1e-15) else { continue };
                for piece in clip_near(&corners).iter().flatten() {
                    rasterise(piece, k, &image, |col, row, depth| {
                        let hit = &mut hits[row * width + col];
                        if depth < hit.depth && depth <= max_depth {
                            let direction = Vector3::new((col as f64 - k.cx) / k.fx, (row as f64 - k.cy) / k.fy, 1.0);
                            let cos_incidence = normal.dot(&direction).abs() / direction.norm();
                            *hit = Hit { depth, cos_incidence, label: part.label };
                        }
                    });
                }
            }
        }
    }

    /// The pixels that can see a body with this camera-frame bounding box (all of them when it
    /// reaches behind the image plane), `None` when none can.
    fn pixel_bounds(&self, aabb: &Aabb) -> Option<PixelRect> {
        let k = &self.intrinsics;
        let (last_col, last_row) = (f64::from(k.width - 1), f64::from(k.height - 1));
        if aabb.maxs.z <= 0.0 {
            return None;
        }
        if aabb.mins.z <= 1e-9 {
            return Some(PixelRect::image(k));
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for corner in aabb.vertices() {
            let pixel = k.project(&corner);
            for axis in 0..2 {
                lo[axis] = lo[axis].min(pixel[axis]);
                hi[axis] = hi[axis].max(pixel[axis]);
            }
        }
        let (lo, hi) = ([(lo[0] - 1.0).floor(), (lo[1] - 1.0).floor()], [(hi[0] + 1.0).ceil(), (hi[1] + 1.0).ceil()]);
        if hi[0] < 0.0 || hi[1] < 0.0 || lo[0] > last_col || lo[1] > last_row {
            return None;
        }
        let clamp = |v: f64, last: f64| v.clamp(0.0, last) as usize;
        Some(PixelRect {
            cols: (clamp(lo[0], last_col), clamp(hi[0], last_col)),
            rows: (clamp(lo[1], last_row), clamp(hi[1], last_row)),
        })
    }
}

/// The artefacts of one frame that are not drawn per pixel.
struct Artefacts {
    /// Each pixel's multipath bias, metres (empty: none).
    multipath: Vec<f64>,
    /// The depth offset of the whole frame, metres.
    frame_offset: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_table_defaults_to_a_kinect_looking_down_at_the_grasp_from_above_the_robot() {
        let config: CameraConfig = toml::from_str("[noise]\nsigma_at_1m = 0.002").unwrap();
        assert_eq!(config.intrinsics, CameraIntrinsics::kinect_v2());
        assert_eq!(config.noise.sigma_at_1m, 0.002);
        assert_eq!(config.noise.grazing_limit_deg, DepthNoise::default().grazing_limit_deg);
        assert!(toml::from_str::<CameraConfig>("eye_ofset = [0.0, 0.0, 1.0]").is_err());
        // The lab as it is by default: the Kinect v2's time-of-flight artefacts on (a key
        // overrides one of them), the pose off by a good hand-eye calibration's error, the arms
        // in view.
        assert_eq!(config.artefacts, KinectArtefacts::default());
        let kinect: CameraConfig = toml::from_str("[artefacts]\nmultipath_gain = 0.2").unwrap();
        assert_eq!(kinect.artefacts, KinectArtefacts { multipath_gain: 0.2, ..KinectArtefacts::default() });
        assert_eq!((config.calibration_error_m, config.calibration_error_deg, config.render_arms), (0.002, 0.3, true));
        let grasp = Point3::new(0.4, 0.1, 0.3);
        let camera_in_world = config.camera_in_world(&grasp).unwrap();
        let eye = grasp + Vector3::new(-0.35, -0.25, 0.68);
        assert!((camera_in_world.translation.vector - eye.coords).norm() < 1e-12);
        // The optical axis goes through the grasp, looking down at about 30° from the vertical.
        let axis = camera_in_world.rotation * Vector3::z();
        assert!((axis - (grasp - eye).normalize()).norm() < 1e-12);
        let tilt = (-axis.z).acos().to_degrees();
        assert!((25.0..35.0).contains(&tilt), "tilt {tilt}°");
        // Image y (down) points towards the robot (world −x) as far as the view allows.
        assert!((camera_in_world.rotation * Vector3::y()).x < -0.8);
    }
}
