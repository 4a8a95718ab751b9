//! The ROS 2 messages of the MCAP archive (`sensor_msgs`, `tf2_msgs`), with their `ros2msg`
//! schemas and CDR encoding ([`super::cdr`]), so that Foxglove, ROS 2 tools and Rerun's MCAP
//! importer can read the recording. Float fields are CDR float64: poses and intrinsics keep full
//! f64 precision.
//!
//! Schemas are the field lines of the ROS 2 `.msg` definitions (comments left out), with every
//! dependent definition appended after a line of 80 `=` and `MSG: pkg/Type`, as rosbag2 writes
//! them.

use super::cdr::{CdrReader, CdrResult, CdrWriter};

const SEPARATOR: &str = "================================================================================\n";

const TIME_MSG: &str = "int32 sec\nuint32 nanosec\n";
const HEADER_MSG: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
const ROI_MSG: &str = "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n";
const VECTOR3_MSG: &str = "float64 x\nfloat64 y\nfloat64 z\n";
pub(super) const POINT_MSG: &str = "float64 x\nfloat64 y\nfloat64 z\n";
pub(super) const POSE_MSG: &str = "Point position\nQuaternion orientation\n";
pub(super) const QUATERNION_MSG: &str = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const TRANSFORM_MSG: &str = "Vector3 translation\nQuaternion rotation\n";
const TRANSFORM_STAMPED_MSG: &str = "std_msgs/Header header\nstring child_frame_id\nTransform transform\n";

/// A `ros2msg` schema: the main definition, then each dependency as `MSG: name` after a separator.
pub(super) fn schema(main: &str, dependencies: &[(&str, &str)]) -> String {
    let mut text = main.to_string();
    for (name, definition) in dependencies {
        text.push_str(SEPARATOR);
        text.push_str("MSG: ");
        text.push_str(name);
        text.push('\n');
        text.push_str(definition);
    }
    text
}

/// A ROS 2 message type: its schema and CDR form.
pub(crate) trait Ros2Message: Sized {
    /// `pkg/msg/Type`.
    const SCHEMA_NAME: &'static str;
    /// The `ros2msg` schema text.
    fn schema_text() -> String;
    /// Writes the fields in declaration order.
    fn write_fields(&self, w: &mut CdrWriter);
    /// Reads the fields in declaration order.
    fn read_fields(r: &mut CdrReader<'_>) -> CdrResult<Self>;

    /// The CDR message, encapsulation header included.
    fn to_cdr(&self) -> Vec<u8> {
        let mut w = CdrWriter::with_capacity(256);
        self.write_fields(&mut w);
        w.into_bytes()
    }

    /// Decodes a CDR message.
    fn from_cdr(bytes: &[u8]) -> CdrResult<Self> {
        Self::read_fields(&mut CdrReader::new(bytes)?).map_err(|e| format!("{}: {e}", Self::SCHEMA_NAME))
    }
}

/// `builtin_interfaces/msg/Time`: a stamp of nanoseconds since the session started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Time {
    pub(crate) sec: i32,
    pub(crate) nanosec: u32,
}

impl Time {
    pub(crate) fn from_nanoseconds(ns: u64) -> Self {
        Self { sec: i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX), nanosec: (ns % 1_000_000_000) as u32 }
    }

    /// Nanoseconds, None for a negative or malformed stamp.
    pub(crate) fn nanoseconds(&self) -> Option<u64> {
        let sec = u64::try_from(self.sec).ok()?;
        (self.nanosec < 1_000_000_000).then(|| sec * 1_000_000_000 + u64::from(self.nanosec))
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Header {
    pub(crate) stamp: Time,
    pub(crate) frame_id: String,
}

impl Header {
    fn write(&self, w: &mut CdrWriter) {
        w.i32(self.stamp.sec);
        w.u32(self.stamp.nanosec);
        w.string(&self.frame_id);
    }

    fn read(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        let stamp = Time { sec: r.i32()?, nanosec: r.u32()? };
        Ok(Self { stamp, frame_id: r.string()? })
    }
}

/// `sensor_msgs/msg/Image` holding 16-bit depth (`16UC1`, little-endian, millimetres).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DepthImage {
    pub(crate) header: Header,
    pub(crate) height: u32,
    pub(crate) width: u32,
    pub(crate) encoding: String,
    pub(crate) is_bigendian: u8,
    /// Row length, bytes.
    pub(crate) step: u32,
    /// Row-major depth values.
    pub(crate) depth: Vec<u16>,
}

impl Ros2Message for DepthImage {
    const SCHEMA_NAME: &'static str = "sensor_msgs/msg/Image";

    fn schema_text() -> String {
        schema(
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data\n",
            &[("std_msgs/Header", HEADER_MSG), ("builtin_interfaces/Time", TIME_MSG)],
        )
    }

    fn write_fields(&self, w: &mut CdrWriter) {
        self.header.write(w);
        w.u32(self.height);
        w.u32(self.width);
        w.string(&self.encoding);
        w.u8(self.is_bigendian);
        w.u32(self.step);
        w.u16_le_as_byte_sequence(&self.depth);
    }

    fn read_fields(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        let header = Header::read(r)?;
        let (height, width, encoding, is_bigendian, step) = (r.u32()?, r.u32()?, r.string()?, r.u8()?, r.u32()?);
        if encoding != "16UC1" && encoding != "mono16" {
            return Err(format!("image encoding {encoding:?} is not 16-bit depth (16UC1)"));
        }
        if is_bigendian != 0 {
            return Err("big-endian depth images are not supported".into());
        }
        let data = r.byte_sequence()?;
        let rows_bytes = u64::from(step) * u64::from(height);
        if u64::from(step) != 2 * u64::from(width) || data.len() as u64 != rows_bytes {
            return Err(format!("{width}x{height} depth image with step {step} holds {} bytes", data.len()));
        }
        let depth = data.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect();
        Ok(Self { header, height, width, encoding, is_bigendian, step, depth })
    }
}

/// `sensor_msgs/msg/CameraInfo` (the ROI is always the full image, no binning).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CameraInfo {
    pub(crate) header: Header,
    pub(crate) height: u32,
    pub(crate) width: u32,
    pub(crate) distortion_model: String,
    pub(crate) d: Vec<f64>,
    /// Row-major 3×3 intrinsic matrix.
    pub(crate) k: [f64; 9],
    /// Row-major 3×3 rectification.
    pub(crate) r: [f64; 9],
    /// Row-major 3×4 projection.
    pub(crate) p: [f64; 12],
}

impl Ros2Message for CameraInfo {
    const SCHEMA_NAME: &'static str = "sensor_msgs/msg/CameraInfo";

    fn schema_text() -> String {
        schema(
            "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\n\
             float64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\nRegionOfInterest roi\n",
            &[
                ("std_msgs/Header", HEADER_MSG),
                ("builtin_interfaces/Time", TIME_MSG),
                ("sensor_msgs/RegionOfInterest", ROI_MSG),
            ],
        )
    }

    fn write_fields(&self, w: &mut CdrWriter) {
        self.header.write(w);
        w.u32(self.height);
        w.u32(self.width);
        w.string(&self.distortion_model);
        w.f64_sequence(&self.d);
        w.f64_array(&self.k);
        w.f64_array(&self.r);
        w.f64_array(&self.p);
        w.u32(0); // binning_x
        w.u32(0); // binning_y
        for roi_field in [0, 0, 0, 0] {
            w.u32(roi_field); // x_offset, y_offset, height, width: all 0 = full image
        }
        w.bool(false); // do_rectify
    }

    fn read_fields(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        let header = Header::read(r)?;
        let (height, width, distortion_model) = (r.u32()?, r.u32()?, r.string()?);
        let d = r.f64_sequence()?;
        let (k, rect, p) = (r.f64_array()?, r.f64_array()?, r.f64_array()?);
        for _binning_and_roi in 0..6 {
            r.u32()?;
        }
        r.bool()?;
        Ok(Self { header, height, width, distortion_model, d, k, r: rect, p })
    }
}

/// `sensor_msgs/msg/JointState`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointState {
    pub(crate) header: Header,
    pub(crate) name: Vec<String>,
    pub(crate) position: Vec<f64>,
    pub(crate) velocity: Vec<f64>,
    pub(crate) effort: Vec<f64>,
}

impl Ros2Message for JointState {
    const SCHEMA_NAME: &'static str = "sensor_msgs/msg/JointState";

    fn schema_text() -> String {
        schema(
            "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
            &[("std_msgs/Header", HEADER_MSG), ("builtin_interfaces/Time", TIME_MSG)],
        )
    }

    fn write_fields(&self, w: &mut CdrWriter) {
        self.header.write(w);
        w.string_sequence(&self.name);
        w.f64_sequence(&self.position);
        w.f64_sequence(&self.velocity);
        w.f64_sequence(&self.effort);
    }

    fn read_fields(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        let header = Header::read(r)?;
        let name = r.string_sequence()?;
        let (position, velocity, effort) = (r.f64_sequence()?, r.f64_sequence()?, r.f64_sequence()?);
        Ok(Self { header, name, position, velocity, effort })
    }
}

/// `geometry_msgs/msg/TransformStamped`: `child_frame_id` in `header.frame_id`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TransformStamped {
    pub(crate) header: Header,
    pub(crate) child_frame_id: String,
    /// Metres.
    pub(crate) translation: [f64; 3],
    /// Unit quaternion x y z w.
    pub(crate) rotation_xyzw: [f64; 4],
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TfMessage {
    pub(crate) transforms: Vec<TransformStamped>,
}

impl Ros2Message for TfMessage {
    const SCHEMA_NAME: &'static str = "tf2_msgs/msg/TFMessage";

    fn schema_text() -> String {
        schema(
            "geometry_msgs/TransformStamped[] transforms\n",
            &[
                ("geometry_msgs/TransformStamped", TRANSFORM_STAMPED_MSG),
                ("std_msgs/Header", HEADER_MSG),
                ("builtin_interfaces/Time", TIME_MSG),
                ("geometry_msgs/Transform", TRANSFORM_MSG),
                ("geometry_msgs/Vector3", VECTOR3_MSG),
                ("geometry_msgs/Quaternion", QUATERNION_MSG),
            ],
        )
    }

    fn write_fields(&self, w: &mut CdrWriter) {
        w.sequence_length(self.transforms.len());
        for t in &self.transforms {
            t.header.write(w);
            w.string(&t.child_frame_id);
            w.f64_array(&t.translation);
            w.f64_array(&t.rotation_xyzw);
        }
    }

    fn read_fields(r: &mut CdrReader<'_>) -> CdrResult<Self> {
        // A transform is at least 8 (stamp) + 5 + 5 (two strings) + 56 (seven float64) bytes.
        let len = r.sequence_length(74)?;
        let transforms = (0..len)
            .map(|_| {
                let header = Header::read(r)?;
                let child_frame_id = r.string()?;
                Ok(TransformStamped { header, child_frame_id, translation: r.f64_array()?, rotation_xyzw: r.f64_array()? })
            })
            .collect::<CdrResult<_>>()?;
        Ok(Self { transforms })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(frame_id: &str) -> Header {
        Header { stamp: Time { sec: 3, nanosec: 250_000_001 }, frame_id: frame_id.into() }
    }

    #[test]
    fn depth_image_round_trips_and_lays_out_fields_as_cdr_requires() {
        let image = DepthImage {
            header: header("cam"),
            height: 2,
            width: 3,
            encoding: "16UC1".into(),
            is_bigendian: 0,
            step: 6,
            depth: vec![0, 1, 0x0102, 65535, 7, 8],
        };
        let bytes = image.to_cdr();
        assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
        let p = &bytes[4..];
        assert_eq!(&p[0..4], &3i32.to_le_bytes()); // stamp.sec
        assert_eq!(&p[4..8], &250_000_001u32.to_le_bytes()); // stamp.nanosec
        assert_eq!(&p[8..16], &[4, 0, 0, 0, b'c', b'a', b'm', 0]); // frame_id, NUL counted
        assert_eq!(&p[16..20], &2u32.to_le_bytes()); // height
        assert_eq!(&p[20..24], &3u32.to_le_bytes()); // width
        assert_eq!(&p[24..34], &[6, 0, 0, 0, b'1', b'6', b'U', b'C', b'1', 0]); // encoding
        assert_eq!(p[34], 0); // is_bigendian
        assert_eq!(&p[35..36], &[0]); // padding to the 4-byte boundary of step
        assert_eq!(&p[36..40], &6u32.to_le_bytes()); // step
        assert_eq!(&p[40..44], &12u32.to_le_bytes()); // data length, bytes
        assert_eq!(&p[44..50], &[0, 0, 1, 0, 2, 1]); // little-endian depth
        assert_eq!(p.len(), 56);
        assert_eq!(DepthImage::from_cdr(&bytes), Ok(image));
    }

    #[test]
    fn camera_info_round_trips_with_float64_aligned_to_8() {
        let info = CameraInfo {
            header: header("cam"),
            height: 424,
            width: 512,
            distortion_model: "plumb_bob".into(),
            d: vec![0.0; 5],
            k: [365.1, 0.0, 256.3, 0.0, 365.7, 212.9, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [365.1, 0.0, 256.3, 0.0, 0.0, 365.7, 212.9, 0.0, 0.0, 0.0, 1.0, 0.0],
        };
        let bytes = info.to_cdr();
        // header 16, height/width 8, "plumb_bob" 4+10 → 38, pad to 40, d length → 44, pad to 48.
        assert_eq!(&bytes[4 + 40..4 + 44], &5u32.to_le_bytes());
        assert_eq!(&bytes[4 + 48..4 + 56], &0.0f64.to_le_bytes());
        let k0 = 4 + 48 + 5 * 8;
        assert_eq!(&bytes[k0..k0 + 8], &365.1f64.to_le_bytes());
        assert_eq!(CameraInfo::from_cdr(&bytes), Ok(info));
    }

    #[test]
    fn joint_state_round_trips_exactly() {
        let state = JointState {
            header: header(""),
            name: vec!["yumi_joint_1_l".into(), "gripper_l_joint".into()],
            position: vec![0.1 + 0.2, -1e-300],
            velocity: vec![f64::MIN_POSITIVE, 3.0],
            effort: vec![],
        };
        assert_eq!(JointState::from_cdr(&state.to_cdr()), Ok(state));
    }

    #[test]
    fn tf_message_round_trips_exactly() {
        let tf = TfMessage {
            transforms: vec![
                TransformStamped {
                    header: header("world"),
                    child_frame_id: "fingertip".into(),
                    translation: [0.1, 0.2 + 1e-17, -0.3],
                    rotation_xyzw: [0.0, 0.0, std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2],
                },
                TransformStamped {
                    header: header("world"),
                    child_frame_id: "pusher".into(),
                    translation: [1.0, 2.0, 3.0],
                    rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
                },
            ],
        };
        assert_eq!(TfMessage::from_cdr(&tf.to_cdr()), Ok(tf));
    }

    #[test]
    fn schemas_append_dependencies_in_the_rosbag2_format() {
        let text = TfMessage::schema_text();
        assert!(text.starts_with("geometry_msgs/TransformStamped[] transforms\n"));
        assert!(text.contains(&format!("\n{}MSG: geometry_msgs/Quaternion\nfloat64 x 0\n", "=".repeat(80) + "\n")));
        assert!(DepthImage::schema_text().contains("MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"));
    }

    #[test]
    fn a_truncated_message_is_an_error() {
        let bytes = JointState { header: header("x"), name: vec!["a".into()], position: vec![1.0], velocity: vec![], effort: vec![] }
            .to_cdr();
        for cut in 0..bytes.len() {
            assert!(JointState::from_cdr(&bytes[..cut]).is_err(), "cut at {cut}");
        }
    }
}
