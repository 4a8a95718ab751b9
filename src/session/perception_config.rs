//! The `[perception]` table of a scenario: the perception pipeline's parameters, and what a
//! session plans on.

use super::motion_gate::MotionGate;
use crate::perception::{CameraRefinementConfig, ClusterFilter, DepthFilter, FreeSpaceFitConfig, FusionConfig, IcpConfig, IcpTargetConfig, RelocaliseConfig};
use serde::{Deserialize, Serialize};

/// Parameters of the perception pipeline (the scenario's optional `[perception]` table).
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionConfig {
    /// Depth filtering before back-projection.
    #[serde(skip)]
    pub depth_filter: DepthFilter,
    /// Radius of the view normals, metres.
    pub normal_radius_m: f64,
    /// Table plane fit: inlier distance, metres.
    pub table_threshold_m: f64,
    /// How far the URDF filter's robot model (each part's convex hull) is inflated, and the
    /// margin of the grippers' boxes that views cannot see into, metres.
    pub robot_margin_m: f64,
    /// The URDF filter drops the readings inside a rendered robot part along their pixel's ray,
    /// the part's depth span widened by this on both sides, metres.
    pub robot_depth_tolerance_m: f64,
    /// Whether each frame's camera pose is refined on the robot it sees near the grasp (the
    /// calibrated pose otherwise): the calibration's residual error then no longer moves the
    /// view against the fingers.
    pub refine_camera: bool,
    /// How the camera's pose is refined.
    #[serde(skip)]
    pub camera_refinement: CameraRefinementConfig,
    /// Views are cropped to this radius around the grasping fingertip, metres.
    pub crop_radius_m: f64,
    /// Registrations leave out the view's points nearer than this to a gripper's body, metres
    /// (fusion keeps them): a time-of-flight camera's depth bends in the concave corners where
    /// the object meets the fingers (multipath; Sarbolandi et al., CVIU 2015, section 5.6,
    /// measure corner errors of about a centimetre), and those points stay with the hand while
    /// the object turns, pulling each registration towards no motion. Default 0.012, chosen
    /// (docs/evaluation.md).
    pub finger_clearance_m: f64,
    /// The clusters of a view kept as the object (smaller ones are specks the table's removal
    /// left).
    #[serde(skip)]
    pub clusters: ClusterFilter,
    /// ICP parameters.
    #[serde(skip)]
    pub icp: IcpConfig,
    /// ICP model structure parameters.
    #[serde(skip)]
    pub icp_target: IcpTargetConfig,
    /// Fusion parameters.
    #[serde(skip)]
    pub fusion: FusionConfig,
    /// The global search in the sliding plane when no local registration is trusted.
    #[serde(skip)]
    pub relocalise: RelocaliseConfig,
    /// The refinement of a registration the earlier frames' free space contradicts.
    #[serde(skip)]
    pub free_space_fit: FreeSpaceFitConfig,
    /// How far a registered grasp may be from the planned motion before a second look must
    /// confirm it.
    #[serde(skip)]
    pub motion_gate: MotionGate,
    /// A registration matching less than this fraction of the view must pass the next test, and
    /// one matching less than the ICP's floor (`icp.min_inlier_ratio`) is refused.
    pub min_view_overlap: f64,
    /// Of the view's points that a registration puts where earlier frames looked (on the model,
    /// or in space they saw free), at least this fraction must match the model.
    pub min_seen_overlap: f64,
    /// The expected push motion is scaled by each of these factors to make ICP's starting
    /// guesses (slip makes the real motion differ from the planned one); the best converged
    /// registration wins.
    pub motion_hypotheses: Vec<f64>,
    /// An estimate whose contact lies further than this from the model's surface means the
    /// object left the grasp, metres.
    pub lost_distance_m: f64,
    /// What a session plans on: the fused model of the frames seen so far (`"perceived"`,
    /// default: the object may be novel, as a user's is) or the scenario's object model
    /// (`"model"`: the known-object baseline, perception only says where it sits).
    pub plan_on: PlanOn,
}

/// The `[perception] plan_on` choice (and `inhand eval --plan-on`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum PlanOn {
    /// The fused model of the frames seen so far, with the space they observed.
    #[default]
    Perceived,
    /// The scenario's mesh or shape, sampled.
    Model,
}

impl PlanOn {
    /// The name in scenario files: `perceived` or `model`.
    pub fn as_str(self) -> &'static str {
        match self {
            PlanOn::Perceived => "perceived",
            PlanOn::Model => "model",
        }
    }

    /// The words in reports.
    pub fn label(self) -> &'static str {
        match self {
            PlanOn::Perceived => "the perceived model (the fused views)",
            PlanOn::Model => "the scenario's known model",
        }
    }
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        Self {
            depth_filter: DepthFilter::default(),
            normal_radius_m: 0.006,
            table_threshold_m: 0.006,
            robot_margin_m: 0.006,
            robot_depth_tolerance_m: 0.004,
            refine_camera: true,
            camera_refinement: CameraRefinementConfig::default(),
            crop_radius_m: 0.3,
            finger_clearance_m: 0.012,
            clusters: ClusterFilter::default(),
            // Elongated round objects (a bottle's body) are weakly conditioned along their axis,
            // their ends still fix it: accept a lower conditioning than the library's default,
            // which still refuses a plane (≈ 2e-4).
            icp: IcpConfig { min_conditioning: 6e-4, min_inlier_ratio: 0.3, ..IcpConfig::default() },
            // In the default evaluation's 778 registrations every one that matched under half of
            // the view (3) was over 10 mm or 0.1 rad wrong, and no right one did; after a turn
            // of half a radian in one push right ones match 0.44-0.47 of it, the rest being
            // surface no frame had seen.
            min_view_overlap: 0.5,
            min_seen_overlap: 0.9,
            icp_target: IcpTargetConfig::default(),
            fusion: FusionConfig::default(),
            relocalise: RelocaliseConfig::default(),
            free_space_fit: FreeSpaceFitConfig::default(),
            motion_gate: MotionGate::default(),
            motion_hypotheses: vec![1.0, 0.6, 1.4, 0.25, 1.8, 0.0],
            lost_distance_m: 0.02,
            plan_on: PlanOn::default(),
        }
    }
}
