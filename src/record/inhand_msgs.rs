//! The session's own MCAP topics as ROS 2 messages (recording schema version 2): the
//! `inhand_msgs` package of `ros2/inhand_msgs/msg/*.msg`, whose texts are the `ros2msg` schemas,
//! CDR-encoded ([`super::cdr`]) like the `sensor_msgs` topics, so that ROS 2 tools (`ros2 bag`,
//! `rosbags`, `mcap-ros2-support`, Foxglove) decode every channel of a recording.
//!
//! Optional values are bounded sequences of at most one element (`T[<=1]`, the ROS 2 idiom);
//! sizes and counts are `uint64`. Values keep full f64 precision, so that replay reads exactly
//! what the session decided.

use super::cdr::{CdrReader, CdrResult, CdrWriter};
use super::events::{
    EstimateCalibration, EstimateRecord, GraspRecord, IcpRecord, PlanRecord, PlannedPush, PoseRecord, PushRecord, SessionOutcome,
    StepRecord, Verdict,
};
use super::mcap_writer::FrameStamp;
use super::ros2::{schema, Ros2Message, POINT_MSG, POSE_MSG, QUATERNION_MSG};

const FRAME_STAMP_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/FrameStamp.msg");
const GRASP_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/Grasp.msg");
const REGISTRATION_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/Registration.msg");
const ESTIMATE_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/Estimate.msg");
const PLANNED_PUSH_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/PlannedPush.msg");
const PLAN_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/Plan.msg");
const EXECUTED_PUSH_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/ExecutedPush.msg");
const STEP_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/Step.msg");
const SESSION_OUTCOME_MSG: &str = include_str!("../../ros2/inhand_msgs/msg/SessionOutcome.msg");

/// A structure nested in a message: its fields in declaration order.
trait CdrStruct: Sized {
    /// The fewest bytes one encoded value takes (bounds a sequence length before allocating).
    const MIN_BYTES: usize;
    fn write(&self, w: &mut CdrWriter);
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self>;
}

fn write_optional<T: CdrStruct>(w: &mut CdrWriter, value: &Option<T>) {
    w.sequence_length(usize::from(value.is_some()));
    if let Some(v) = value {
        v.write(w);
    }
}

fn read_optional<T: CdrStruct>(r: &mut CdrReader<'_>, field: &str) -> CdrResult<Option<T>> {
    match r.sequence_length(T::MIN_BYTES)? {
        0 => Ok(None),
        1 => T::read(r).map(Some),
        n => Err(format!("{field} holds {n} values (at most 1)")),
    }
}

fn write_sequence<T: CdrStruct>(w: &mut CdrWriter, values: &[T]) {
    w.sequence_length(values.len());
    for v in values {
        v.write(w);
    }
}

fn read_sequence<T: CdrStruct>(r: &mut CdrReader<'_>) -> CdrResult<Vec<T>> {
    let len = r.sequence_length(T::MIN_BYTES)?;
    (0..len).map(|_| T::read(r)).collect()
}

fn write_count(w: &mut CdrWriter, count: usize) {
    w.u64(count as u64);
}

fn read_count(r: &mut CdrReader<'_>, field: &str) -> CdrResult<usize> {
    let value = r.u64()?;
    usize::try_from(value).map_err(|_| format!("{field} {value} does not fit this machine's usize"))
}

/// A `float64[<=N]` holding none or exactly `N` values.
fn read_optional_f64s<const N: usize>(r: &mut CdrReader<'_>, field: &str) -> CdrResult<Option<[f64; N]>> {
    let values = r.f64_sequence()?;
    match values.len() {
        0 => Ok(None),
        n if n == N => Ok(values.try_into().ok()),
        n => Err(format!("{field} holds {n} values (0 or {N})")),
    }
}

/// `geometry_msgs/Pose`: position, then orientation x y z w (the layout of [`PoseRecord`]).
impl CdrStruct for PoseRecord {
    const MIN_BYTES: usize = 56;
    fn write(&self, w: &mut CdrWriter) {
        w.f64_array(&self.translation);
        w.f64_array(&self.rotation_xyzw);
    }
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self { translation: r.f64_array()?, rotation_xyzw: r.f64_array()? })
    }
}

/// `geometry_msgs/Point`.
impl CdrStruct for [f64; 3] {
    const MIN_BYTES: usize = 24;
    fn write(&self, w: &mut CdrWriter) {
        w.f64_array(self);
    }
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        r.f64_array()
    }
}

/// `inhand_msgs/Grasp`.
impl CdrStruct for GraspRecord {
    const MIN_BYTES: usize = 80;
    fn write(&self, w: &mut CdrWriter) {
        w.f64_array(&self.contact);
        w.f64(self.angle);
        self.object_in_fingertip.write(w);
    }
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self { contact: r.f64_array()?, angle: r.f64()?, object_in_fingertip: PoseRecord::read(r)? })
    }
}

/// `inhand_msgs/Registration`.
impl CdrStruct for IcpRecord {
    const MIN_BYTES: usize = 33;
    fn write(&self, w: &mut CdrWriter) {
        w.bool(self.converged);
        w.string(&self.status);
        write_count(w, self.iterations);
        w.f64(self.inlier_ratio);
        w.f64(self.rmse);
    }
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self {
            converged: r.bool()?,
            status: r.string()?,
            iterations: read_count(r, "icp.iterations")?,
            inlier_ratio: r.f64()?,
            rmse: r.f64()?,
        })
    }
}

/// `inhand_msgs/Estimate`.
impl CdrStruct for EstimateRecord {
    const MIN_BYTES: usize = GraspRecord::MIN_BYTES + 32;
    fn write(&self, w: &mut CdrWriter) {
        self.grasp.write(w);
        w.f64(self.position_sigma_m);
        w.f64(self.angle_sigma_rad);
        write_optional(w, &self.icp);
        write_count(w, self.model_points);
        w.f64_sequence(&self.frame_times);
    }
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self {
            grasp: GraspRecord::read(r)?,
            position_sigma_m: r.f64()?,
            angle_sigma_rad: r.f64()?,
            icp: read_optional(r, "estimate.icp")?,
            model_points: read_count(r, "estimate.model_points")?,
            frame_times: r.f64_sequence()?,
        })
    }
}

/// `inhand_msgs/PlannedPush`.
impl CdrStruct for PlannedPush {
    const MIN_BYTES: usize = 5 + 48 + 8 + 24;
    fn write(&self, w: &mut CdrWriter) {
        w.string(&self.kind);
        w.f64_array(&self.push_point);
        w.f64_array(&self.push_direction);
        w.f64_sequence(self.rotation.as_slice());
        w.f64_sequence(self.translation.as_ref().map_or(&[][..], |t| &t[..]));
        w.f64_array(&self.contact_before);
        w.f64(self.angle_before);
    }
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self {
            kind: r.string()?,
            push_point: r.f64_array()?,
            push_direction: r.f64_array()?,
            rotation: read_optional_f64s::<1>(r, "push.rotation")?.map(|[v]| v),
            translation: read_optional_f64s::<2>(r, "push.translation")?,
            contact_before: r.f64_array()?,
            angle_before: r.f64()?,
        })
    }
}

/// `inhand_msgs/Plan`.
impl CdrStruct for PlanRecord {
    const MIN_BYTES: usize = 4 + 24;
    fn write(&self, w: &mut CdrWriter) {
        write_sequence(w, &self.pushes);
        w.f64_array(&self.final_contact);
        w.f64(self.final_angle);
    }
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self { pushes: read_sequence(r)?, final_contact: r.f64_array()?, final_angle: r.f64()? })
    }
}

/// `inhand_msgs/ExecutedPush`.
impl CdrStruct for PushRecord {
    const MIN_BYTES: usize = 8 + PlannedPush::MIN_BYTES + 5;
    fn write(&self, w: &mut CdrWriter) {
        write_count(w, self.plan_index);
        self.push.write(w);
        w.string_sequence(&self.report);
        w.bool(self.executed);
    }
    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self {
            plan_index: read_count(r, "push.plan_index")?,
            push: PlannedPush::read(r)?,
            report: r.string_sequence()?,
            executed: r.bool()?,
        })
    }
}

impl Ros2Message for FrameStamp {
    const SCHEMA_NAME: &'static str = "inhand_msgs/msg/FrameStamp";
    fn schema_text() -> String {
        FRAME_STAMP_MSG.to_string()
    }
    fn write_fields(&self, w: &mut CdrWriter) {
        write_count(w, self.step);
        w.f64(self.timestamp);
    }
    fn read_fields(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self { step: read_count(r, "step")?, timestamp: r.f64()? })
    }
}

impl Ros2Message for StepRecord {
    const SCHEMA_NAME: &'static str = "inhand_msgs/msg/Step";
    fn schema_text() -> String {
        schema(
            STEP_MSG,
            &[
                ("inhand_msgs/Estimate", ESTIMATE_MSG),
                ("inhand_msgs/Grasp", GRASP_MSG),
                ("geometry_msgs/Pose", POSE_MSG),
                ("geometry_msgs/Point", POINT_MSG),
                ("geometry_msgs/Quaternion", QUATERNION_MSG),
                ("inhand_msgs/Registration", REGISTRATION_MSG),
                ("inhand_msgs/Plan", PLAN_MSG),
                ("inhand_msgs/PlannedPush", PLANNED_PUSH_MSG),
                ("inhand_msgs/ExecutedPush", EXECUTED_PUSH_MSG),
            ],
        )
    }
    fn write_fields(&self, w: &mut CdrWriter) {
        write_count(w, self.step);
        w.f64(self.time);
        write_optional(w, &self.estimate);
        write_optional(w, &self.truth);
        write_optional(w, &self.plan);
        write_optional(w, &self.push);
        w.string(&self.decision);
        write_sequence(w, &self.avoided);
    }
    fn read_fields(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self {
            step: read_count(r, "step")?,
            time: r.f64()?,
            estimate: read_optional(r, "estimate")?,
            truth: read_optional(r, "truth")?,
            plan: read_optional(r, "plan")?,
            push: read_optional(r, "push")?,
            decision: r.string()?,
            avoided: read_sequence(r)?,
        })
    }
}

impl Ros2Message for SessionOutcome {
    const SCHEMA_NAME: &'static str = "inhand_msgs/msg/SessionOutcome";
    fn schema_text() -> String {
        SESSION_OUTCOME_MSG.to_string()
    }
    fn write_fields(&self, w: &mut CdrWriter) {
        w.bool(self.success);
        w.u64(self.seed);
        write_count(w, self.pushes_executed);
        write_count(w, self.replans);
        w.f64(self.position_error_m);
        w.f64(self.angle_error_rad);
        w.f64(self.estimate_error_m);
        w.f64(self.estimate_error_rad);
        w.string(self.verdict.as_str());
        write_count(w, self.calibration.checked);
        write_count(w, self.calibration.covered);
        w.f64_sequence(&self.robot_point_fractions);
        w.f64_sequence(&self.registered_errors_m);
        w.f64_sequence(&self.registered_errors_rad);
    }
    fn read_fields(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        Ok(Self {
            success: r.bool()?,
            seed: r.u64()?,
            pushes_executed: read_count(r, "pushes_executed")?,
            replans: read_count(r, "replans")?,
            position_error_m: r.f64()?,
            angle_error_rad: r.f64()?,
            estimate_error_m: r.f64()?,
            estimate_error_rad: r.f64()?,
            verdict: {
                let text = r.string()?;
                Verdict::parse(&text).ok_or_else(|| format!("unknown verdict {text:?}"))?
            },
            // Recordings made before the calibration fields end here.
            calibration: if r.at_end() {
                EstimateCalibration::default()
            } else {
                EstimateCalibration { checked: read_count(r, "estimates_checked")?, covered: read_count(r, "estimates_covered")? }
            },
            // Recordings made before the robot's points were counted end here.
            robot_point_fractions: r.trailing_f64_sequence()?,
            // Recordings made before the estimates' errors were kept end here.
            registered_errors_m: r.trailing_f64_sequence()?,
            registered_errors_rad: r.trailing_f64_sequence()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64) -> PoseRecord {
        PoseRecord { translation: [x, 0.2 + 1e-17, -0.3], rotation_xyzw: [0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2] }
    }

    fn push(kind: &str) -> PlannedPush {
        let rotation = kind == "rotation";
        PlannedPush {
            kind: kind.into(),
            push_point: [0.01, -0.02, 0.03],
            push_direction: [0.0, 1.0, 0.0],
            rotation: rotation.then_some(0.1 + 0.2),
            translation: (!rotation).then_some([0.004, -1e-300]),
            contact_before: [0.001, 0.002],
            angle_before: -3.0,
        }
    }

    fn full_step() -> StepRecord {
        let grasp = GraspRecord { contact: [0.01, -0.002], angle: 0.5, object_in_fingertip: pose(0.1) };
        StepRecord {
            step: 3,
            time: 12.345_678_901_234,
            estimate: Some(EstimateRecord {
                grasp,
                position_sigma_m: 1e-4,
                angle_sigma_rad: 2e-3,
                icp: Some(IcpRecord { converged: true, status: "converged".into(), iterations: 17, inlier_ratio: 0.93, rmse: 4e-4 }),
                model_points: 12_345,
                frame_times: vec![10.0, 10.1],
            }),
            truth: Some(GraspRecord { object_in_fingertip: pose(0.2), ..grasp }),
            plan: Some(PlanRecord { pushes: vec![push("rotation"), push("translation")], final_contact: [0.0, 0.03], final_angle: 1.2 }),
            push: Some(PushRecord { plan_index: 0, push: push("rotation"), report: vec!["approach: ok".into(), "push: ok".into()], executed: true }),
            decision: "push".into(),
            avoided: vec![[0.1, 0.2, 0.3], [-0.1, 0.0, 1e-9]],
        }
    }

    fn empty_step() -> StepRecord {
        StepRecord { step: 0, time: 0.0, estimate: None, truth: None, plan: None, push: None, decision: "look_again".into(), avoided: vec![] }
    }

    #[test]
    fn steps_round_trip_exactly_with_and_without_their_optional_parts() {
        for step in [full_step(), empty_step()] {
            assert_eq!(StepRecord::from_cdr(&step.to_cdr()), Ok(step));
        }
        let mut first_view = full_step();
        first_view.estimate.as_mut().expect("estimate").icp = None;
        assert_eq!(StepRecord::from_cdr(&first_view.to_cdr()), Ok(first_view));
    }

    #[test]
    fn frame_stamps_and_outcomes_round_trip_exactly() {
        let stamp = FrameStamp { step: 7, timestamp: 1.000_000_000_3 };
        assert_eq!(FrameStamp::from_cdr(&stamp.to_cdr()), Ok(stamp));
        for verdict in Verdict::ALL {
            let outcome = SessionOutcome {
                success: verdict == Verdict::Reached,
                seed: u64::MAX,
                pushes_executed: 4,
                replans: 3,
                position_error_m: 0.011,
                angle_error_rad: 0.01,
                estimate_error_m: 6e-4,
                estimate_error_rad: 2e-3,
                verdict,
                calibration: EstimateCalibration { checked: 5, covered: 4 },
                robot_point_fractions: vec![0.0, 0.1 + 0.2, 1e-300],
                registered_errors_m: vec![1e-3 / 3.0, 0.0, 2e-4, 5e-3, 1e-300],
                registered_errors_rad: vec![0.01 / 7.0, 0.0, 3e-4, 1e-3, 0.2],
            };
            assert_eq!(SessionOutcome::from_cdr(&outcome.to_cdr()), Ok(outcome));
        }
    }

    #[test]
    fn outcomes_recorded_before_the_calibration_and_robot_point_fields_read_with_none() {
        // The message as recordings before those fields wrote it: it ends with the verdict, or
        // (before the robot's points were counted) with the calibration counts.
        let older = |calibration: bool| {
            let mut w = CdrWriter::with_capacity(128);
            w.bool(true);
            w.u64(3);
            for count in [2u64, 1] {
                w.u64(count);
            }
            for value in [0.001, 0.01, 2e-4, 1e-3] {
                w.f64(value);
            }
            w.string("reached");
            if calibration {
                w.u64(5);
                w.u64(4);
            }
            SessionOutcome::from_cdr(&w.into_bytes()).expect("an older outcome reads")
        };
        let outcome = older(false);
        assert_eq!((outcome.verdict, outcome.pushes_executed, outcome.replans), (Verdict::Reached, 2, 1));
        assert_eq!(outcome.calibration, EstimateCalibration::default());
        let outcome = older(true);
        assert_eq!(outcome.calibration, EstimateCalibration { checked: 5, covered: 4 });
        assert!(outcome.robot_point_fractions.is_empty());
        assert!(outcome.registered_errors_m.is_empty() && outcome.registered_errors_rad.is_empty());
    }

    #[test]
    fn an_empty_step_lays_out_its_fields_as_cdr_requires() {
        let bytes = empty_step().to_cdr();
        let p = &bytes[4..];
        assert_eq!(&p[0..8], &0u64.to_le_bytes()); // step
        assert_eq!(&p[8..16], &0.0f64.to_le_bytes()); // time
        assert_eq!(&p[16..32], &[0u8; 16]); // four empty optional sequences
        assert_eq!(&p[32..36], &11u32.to_le_bytes()); // "look_again" + NUL
        assert_eq!(&p[36..47], b"look_again\0");
        assert_eq!(&p[47..48], &[0]); // padding to the 4-byte boundary of the avoided count
        assert_eq!(&p[48..52], &0u32.to_le_bytes());
        assert_eq!(p.len(), 52);
    }

    #[test]
    fn every_cut_of_a_message_is_an_error() {
        let bytes = full_step().to_cdr();
        for cut in 0..bytes.len() {
            assert!(StepRecord::from_cdr(&bytes[..cut]).is_err(), "cut at {cut}");
        }
    }

    #[test]
    fn an_optional_of_two_values_and_an_unknown_verdict_are_refused() {
        let mut w = CdrWriter::with_capacity(0);
        write_count(&mut w, 0);
        w.f64(0.0);
        w.sequence_length(2);
        let bytes = [w.into_bytes(), full_step().to_cdr()[4..].to_vec()].concat();
        let error = StepRecord::from_cdr(&bytes).expect_err("two estimates");
        assert!(error.contains("estimate holds 2 values"), "{error}");

        let outcome = SessionOutcome::from_cdr(&empty_outcome_with_verdict("won"));
        assert!(outcome.expect_err("unknown verdict").contains("unknown verdict \"won\""));
    }

    fn empty_outcome_with_verdict(verdict: &str) -> Vec<u8> {
        let mut w = CdrWriter::with_capacity(0);
        w.bool(true);
        for _ in 0..3 {
            w.u64(0);
        }
        for _ in 0..4 {
            w.f64(0.0);
        }
        w.string(verdict);
        w.into_bytes()
    }

    /// Every type a schema's fields use is a primitive or defined after a `MSG:` line.
    #[test]
    fn schemas_define_every_type_they_use() {
        const PRIMITIVES: [&str; 5] = ["bool", "uint64", "float64", "string", "int32"];
        for text in [StepRecord::schema_text(), SessionOutcome::schema_text(), FrameStamp::schema_text()] {
            let defined: Vec<&str> = text.lines().filter_map(|l| l.strip_prefix("MSG: ")).collect();
            for line in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("MSG: ") && !l.starts_with('=') && !l.is_empty()) {
                let ty = line.split_whitespace().next().unwrap_or_default();
                let base = ty.split('[').next().unwrap_or_default();
                let qualified = if base.contains('/') || PRIMITIVES.contains(&base) {
                    base.to_string()
                } else {
                    // Unqualified names resolve in the defining package (geometry_msgs here).
                    format!("geometry_msgs/{base}")
                };
                assert!(PRIMITIVES.contains(&base) || defined.contains(&qualified.as_str()), "{qualified} is not defined in\n{text}");
            }
        }
    }
}
