//! The ROS 1 message and service types the node uses, written by hand (no `rosrust_msg`, which
//! needs the `.msg` files at build time): TCPROS little-endian serialisation field by field, each
//! type's MD5 sum as `rosmsg md5` prints it (ROS's hash of the definition with its dependencies'
//! hashes), and the conversions to and from the flavour-independent [`crate::msgs`]. The sums are
//! checked by the tests against Debian's ROS tools, which refuse a mismatch.
//!
//! To add a message: its struct, a `ros1_message!` line (name, MD5, definition, fields in order),
//! and a conversion to [`crate::msgs`] if the node takes it in.

use crate::msgs::{self, ServiceReply};
use rosrust::{Duration as RosDuration, Message, RosMsg, Time};
use std::io;

const HEADER_DEF: &str = "uint32 seq\ntime stamp\nstring frame_id\n";

fn full_definition(own: &str, deps: &[(&str, &str)]) -> String {
    let mut s = own.to_string();
    for (name, def) in deps {
        s.push_str("\n================================================================================\nMSG: ");
        s.push_str(name);
        s.push('\n');
        s.push_str(def);
    }
    s
}

/// TCPROS serialisation of one field: primitives as `rosrust` writes them, variable-length
/// arrays as a `u32` count then the elements, nested messages field by field.
trait Wire: Sized {
    fn put<W: io::Write>(&self, w: &mut W) -> io::Result<()>;
    fn get<R: io::Read>(r: &mut R) -> io::Result<Self>;
}

macro_rules! wire_via_rosmsg {
    ($($t:ty),*) => {$(
        impl Wire for $t {
            fn put<W: io::Write>(&self, w: &mut W) -> io::Result<()> {
                RosMsg::encode(self, w)
            }
            fn get<R: io::Read>(r: &mut R) -> io::Result<Self> {
                RosMsg::decode(r)
            }
        }
    )*};
}
wire_via_rosmsg!(bool, u32, f64, String, Time, RosDuration);

impl<T: Wire> Wire for Vec<T> {
    fn put<W: io::Write>(&self, w: &mut W) -> io::Result<()> {
        let n = u32::try_from(self.len())
            .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "array too long"))?;
        n.put(w)?;
        self.iter().try_for_each(|x| x.put(w))
    }
    fn get<R: io::Read>(r: &mut R) -> io::Result<Self> {
        let n = u32::get(r)? as usize;
        // Do not trust the count for the allocation: grow as elements actually arrive.
        let mut v = Vec::with_capacity(n.min(4096));
        for _ in 0..n {
            v.push(T::get(r)?);
        }
        Ok(v)
    }
}

/// Implements `Wire`, `RosMsg` (fields in order) and `Message` for a struct.
macro_rules! ros1_message {
    ($ty:ident, $name:expr, $md5:expr, $def:expr, [$($field:ident),*]) => {
        impl Wire for $ty {
            fn put<W: io::Write>(&self, w: &mut W) -> io::Result<()> {
                $( self.$field.put(w)?; )*
                Ok(())
            }
            fn get<R: io::Read>(r: &mut R) -> io::Result<Self> {
                Ok(Self { $( $field: Wire::get(r)?, )* })
            }
        }
        impl RosMsg for $ty {
            fn encode<W: io::Write>(&self, mut w: W) -> io::Result<()> {
                self.put(&mut w)
            }
            fn decode<R: io::Read>(mut r: R) -> io::Result<Self> {
                Self::get(&mut r)
            }
        }
        impl Message for $ty {
            fn msg_definition() -> String {
                $def
            }
            fn md5sum() -> String {
                $md5.to_string()
            }
            fn msg_type() -> String {
                $name.to_string()
            }
        }
    };
}

/// `std_msgs/Header` (ROS 1: with `seq`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Header {
    /// Sequence number.
    pub seq: u32,
    /// Stamp.
    pub stamp: Time,
    /// Frame.
    pub frame_id: String,
}
ros1_message!(
    Header,
    "std_msgs/Header",
    "2176decaecbce78abc3b96ef049fabed",
    HEADER_DEF.to_string(),
    [seq, stamp, frame_id]
);

/// `std_msgs/String`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}
ros1_message!(
    StringMsg,
    "std_msgs/String",
    "992ce8a1687cec8c8bd883ec73ca41d1",
    "string data\n".to_string(),
    [data]
);

/// `sensor_msgs/JointState`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointState {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions (rad).
    pub position: Vec<f64>,
    /// Velocities (rad/s).
    pub velocity: Vec<f64>,
    /// Efforts (empty).
    pub effort: Vec<f64>,
}
ros1_message!(
    JointState,
    "sensor_msgs/JointState",
    "3066dcd76a6cfaef579bd0f34173e9fd",
    full_definition(
        "Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
        &[("std_msgs/Header", HEADER_DEF)]
    ),
    [header, name, position, velocity, effort]
);

/// `armlab_msgs/RobotState`: CPR's `/robot_state` content.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RobotState {
    /// Header.
    pub header: Header,
    /// Speed override `0..1`.
    pub override_factor: f64,
    /// Status flags.
    pub status_flags: u32,
}
ros1_message!(
    RobotState,
    "armlab_msgs/RobotState",
    "a5314d1c1ed0af49e669cdb19404123e",
    full_definition(
        "Header header\nfloat64 Override\nuint32 StatusFlags\n",
        &[("std_msgs/Header", HEADER_DEF)]
    ),
    [header, override_factor, status_flags]
);

/// `control_msgs/JointJog`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointJog {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Displacements (rad).
    pub displacements: Vec<f64>,
    /// Velocities (fractions of the maximum).
    pub velocities: Vec<f64>,
    /// Duration (s).
    pub duration: f64,
}
ros1_message!(
    JointJog,
    "control_msgs/JointJog",
    "1685da700c8c2e1254afc92a5fb89c96",
    full_definition(
        "Header header\nstring[] joint_names\nfloat64[] displacements\nfloat64[] velocities\nfloat64 duration\n",
        &[("std_msgs/Header", HEADER_DEF)]
    ),
    [header, joint_names, displacements, velocities, duration]
);

const POINT_DEF: &str = "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\nduration time_from_start\n";

/// `trajectory_msgs/JointTrajectoryPoint`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointTrajectoryPoint {
    /// Positions (rad).
    pub positions: Vec<f64>,
    /// Velocities (rad/s, one per joint name or none; see `msgs::JointTrajectoryPoint`).
    pub velocities: Vec<f64>,
    /// Accelerations (ignored).
    pub accelerations: Vec<f64>,
    /// Efforts (ignored).
    pub effort: Vec<f64>,
    /// Time from the start.
    pub time_from_start: RosDuration,
}
ros1_message!(
    JointTrajectoryPoint,
    "trajectory_msgs/JointTrajectoryPoint",
    "f3cd1e1c4d320c79d6985c904ae5dcd3",
    POINT_DEF.to_string(),
    [
        positions,
        velocities,
        accelerations,
        effort,
        time_from_start
    ]
);

/// `trajectory_msgs/JointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointTrajectory {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Points.
    pub points: Vec<JointTrajectoryPoint>,
}
ros1_message!(
    JointTrajectory,
    "trajectory_msgs/JointTrajectory",
    "65b4f94a94d1ed67169da35a02f33d3f",
    full_definition(
        "Header header\nstring[] joint_names\nJointTrajectoryPoint[] points\n",
        &[
            ("std_msgs/Header", HEADER_DEF),
            ("trajectory_msgs/JointTrajectoryPoint", POINT_DEF)
        ]
    ),
    [header, joint_names, points]
);

/// `geometry_msgs/Point`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Point {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
}
ros1_message!(
    Point,
    "geometry_msgs/Point",
    "4a842b65f413084dc2b10fb484ea7f17",
    "float64 x\nfloat64 y\nfloat64 z\n".to_string(),
    [x, y, z]
);

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}
ros1_message!(
    Quaternion,
    "geometry_msgs/Quaternion",
    "a779879fadf0160734f906b8c19c7004",
    "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n".to_string(),
    [x, y, z, w]
);

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}
ros1_message!(
    Pose,
    "geometry_msgs/Pose",
    "e45d45a5a1ce597b249e23fb30fc871f",
    "Point position\nQuaternion orientation\n".to_string(),
    [position, orientation]
);

/// `geometry_msgs/PoseStamped`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoseStamped {
    /// Header.
    pub header: Header,
    /// Pose.
    pub pose: Pose,
}
ros1_message!(
    PoseStamped,
    "geometry_msgs/PoseStamped",
    "d3812c3cbc69362b77dc0b19b345f8f5",
    full_definition(
        "Header header\nPose pose\n",
        &[
            ("std_msgs/Header", HEADER_DEF),
            (
                "geometry_msgs/Pose",
                "Point position\nQuaternion orientation\n"
            ),
            ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
            (
                "geometry_msgs/Quaternion",
                "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
            )
        ]
    ),
    [header, pose]
);

const VECTOR3_DEF: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION_DEF: &str = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
const TRANSFORM_DEF: &str = "Vector3 translation\nQuaternion rotation\n";
const TRANSFORM_STAMPED_DEF: &str = "Header header\nstring child_frame_id\nTransform transform\n";

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}
ros1_message!(
    Vector3,
    "geometry_msgs/Vector3",
    "4a842b65f413084dc2b10fb484ea7f17",
    VECTOR3_DEF.to_string(),
    [x, y, z]
);

/// `geometry_msgs/Transform`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Transform {
    /// Translation (m).
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}
ros1_message!(
    Transform,
    "geometry_msgs/Transform",
    "ac9eff44abf714214112b05d54a3cf9b",
    full_definition(
        TRANSFORM_DEF,
        &[
            ("geometry_msgs/Vector3", VECTOR3_DEF),
            ("geometry_msgs/Quaternion", QUATERNION_DEF)
        ]
    ),
    [translation, rotation]
);

/// `geometry_msgs/TransformStamped`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TransformStamped {
    /// Header (`frame_id`: the parent link).
    pub header: Header,
    /// The child link.
    pub child_frame_id: String,
    /// The child's pose in the parent.
    pub transform: Transform,
}
ros1_message!(
    TransformStamped,
    "geometry_msgs/TransformStamped",
    "b5764a33bfeb3588febc2682852579b0",
    full_definition(
        TRANSFORM_STAMPED_DEF,
        &[
            ("std_msgs/Header", HEADER_DEF),
            ("geometry_msgs/Transform", TRANSFORM_DEF),
            ("geometry_msgs/Vector3", VECTOR3_DEF),
            ("geometry_msgs/Quaternion", QUATERNION_DEF)
        ]
    ),
    [header, child_frame_id, transform]
);

/// `tf2_msgs/TFMessage`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}
ros1_message!(
    TfMessage,
    "tf2_msgs/TFMessage",
    "94810edda583a504dfda3829e70d7eec",
    full_definition(
        "geometry_msgs/TransformStamped[] transforms\n",
        &[
            ("geometry_msgs/TransformStamped", TRANSFORM_STAMPED_DEF),
            ("std_msgs/Header", HEADER_DEF),
            ("geometry_msgs/Transform", TRANSFORM_DEF),
            ("geometry_msgs/Vector3", VECTOR3_DEF),
            ("geometry_msgs/Quaternion", QUATERNION_DEF)
        ]
    ),
    [transforms]
);

pub(super) fn tf_message(ts: &[crate::tf::Transform], stamp: Time) -> TfMessage {
    TfMessage {
        transforms: ts
            .iter()
            .map(|t| TransformStamped {
                header: Header {
                    seq: 0,
                    stamp,
                    frame_id: t.parent.clone(),
                },
                child_frame_id: t.child.clone(),
                transform: Transform {
                    translation: Vector3 {
                        x: t.translation[0],
                        y: t.translation[1],
                        z: t.translation[2],
                    },
                    rotation: Quaternion {
                        x: t.rotation[0],
                        y: t.rotation[1],
                        z: t.rotation[2],
                        w: t.rotation[3],
                    },
                },
            })
            .collect(),
    }
}

/// A service request or response without fields (`std_srvs/Trigger`'s request).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Empty;

impl RosMsg for Empty {
    fn encode<W: io::Write>(&self, _w: W) -> io::Result<()> {
        Ok(())
    }
    fn decode<R: io::Read>(_r: R) -> io::Result<Self> {
        Ok(Empty)
    }
}

/// `std_srvs/Trigger` response, also `armlab_msgs/RobotCommand`'s.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriggerResponse {
    /// Carried out.
    pub success: bool,
    /// What was done, or why not.
    pub message: String,
}
ros1_message!(
    TriggerResponse,
    "std_srvs/TriggerResponse",
    "937c9679a518e3a18d831e57125ea522",
    "bool success\nstring message\n".to_string(),
    [success, message]
);

impl From<ServiceReply> for TriggerResponse {
    fn from(r: ServiceReply) -> Self {
        TriggerResponse {
            success: r.success,
            message: r.message,
        }
    }
}

/// `armlab_msgs/RobotCommand` request.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RobotCommandRequest {
    /// A `/robot_command` text.
    pub command: String,
}
ros1_message!(
    RobotCommandRequest,
    "armlab_msgs/RobotCommandRequest",
    "c348f8d8cd3a80f54328aa4159009109",
    "string command\n".to_string(),
    [command]
);

/// Implements `RosMsg` (no payload), `Message` and `ServicePair` for a service type. The
/// service MD5 is genmsg's: the MD5 of the request's MD5 text followed by the response's.
macro_rules! ros1_service {
    ($ty:ident, $name:expr, $md5:expr, $req:ty, $res:ty) => {
        impl RosMsg for $ty {
            fn encode<W: io::Write>(&self, _w: W) -> io::Result<()> {
                Ok(())
            }
            fn decode<R: io::Read>(_r: R) -> io::Result<Self> {
                Ok($ty)
            }
        }
        impl Message for $ty {
            fn msg_definition() -> String {
                String::new()
            }
            fn md5sum() -> String {
                $md5.to_string()
            }
            fn msg_type() -> String {
                $name.to_string()
            }
        }
        impl rosrust::ServicePair for $ty {
            type Request = $req;
            type Response = $res;
        }
    };
}

/// The `std_srvs/Trigger` service (MD5 of `"" + "bool success\nstring message"`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trigger;
ros1_service!(
    Trigger,
    "std_srvs/Trigger",
    "937c9679a518e3a18d831e57125ea522",
    Empty,
    TriggerResponse
);

/// The `armlab_msgs/RobotCommand` service: `string command` --- `bool success`,
/// `string message` (MD5 of `"string command" + "bool success\nstring message"`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RobotCommand;
ros1_service!(
    RobotCommand,
    "armlab_msgs/RobotCommand",
    "c348f8d8cd3a80f54328aa4159009109",
    RobotCommandRequest,
    TriggerResponse
);

impl From<&JointJog> for msgs::JointJog {
    fn from(m: &JointJog) -> Self {
        msgs::JointJog {
            joint_names: m.joint_names.clone(),
            displacements: m.displacements.clone(),
            velocities: m.velocities.clone(),
            duration: m.duration,
        }
    }
}

impl From<&JointTrajectory> for msgs::JointTrajectory {
    fn from(m: &JointTrajectory) -> Self {
        msgs::JointTrajectory {
            joint_names: m.joint_names.clone(),
            points: m
                .points
                .iter()
                .map(|p| msgs::JointTrajectoryPoint {
                    positions: p.positions.clone(),
                    velocities: p.velocities.clone(),
                    time_from_start: f64::from(p.time_from_start.sec)
                        + f64::from(p.time_from_start.nsec) * 1e-9,
                })
                .collect(),
        }
    }
}

impl From<&PoseStamped> for msgs::PoseGoal {
    fn from(m: &PoseStamped) -> Self {
        let p = &m.pose;
        msgs::PoseGoal {
            frame_id: m.header.frame_id.clone(),
            position: [p.position.x, p.position.y, p.position.z],
            orientation: [
                p.orientation.x,
                p.orientation.y,
                p.orientation.z,
                p.orientation.w,
            ],
        }
    }
}

pub(super) fn now_stamp() -> Time {
    stamp(std::time::SystemTime::now())
}

pub(super) fn stamp(t: std::time::SystemTime) -> Time {
    let d = t.duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    Time {
        sec: u32::try_from(d.as_secs()).unwrap_or(u32::MAX),
        nsec: d.subsec_nanos(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use armlab::robots::MOVER6_JOINT_NAMES;

    #[test]
    fn joint_state_serialises_as_tcpros() {
        let m = JointState {
            header: Header {
                seq: 7,
                stamp: Time { sec: 1, nsec: 2 },
                frame_id: "a".into(),
            },
            name: vec!["j".into()],
            position: vec![1.0],
            velocity: vec![],
            effort: vec![],
        };
        let mut b = Vec::new();
        m.encode(&mut b).unwrap();
        // Little endian: seq, secs, nsecs, "a" (len 1), names [1 x "j"], position [1.0], 2 empty.
        let mut want = vec![7, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, b'a'];
        want.extend([1, 0, 0, 0, 1, 0, 0, 0, b'j']);
        want.extend([1, 0, 0, 0]);
        want.extend(1.0f64.to_le_bytes());
        want.extend([0; 8]);
        assert_eq!(b, want);
        assert_eq!(JointState::decode(&b[..]).unwrap(), m);
    }

    #[test]
    fn trajectory_roundtrip() {
        let m = JointTrajectory {
            header: Header::default(),
            joint_names: MOVER6_JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
            points: vec![JointTrajectoryPoint {
                positions: vec![0.1; 6],
                velocities: vec![0.0, 0.25, 0.0, 0.0, 0.0, -0.5],
                time_from_start: RosDuration {
                    sec: 1,
                    nsec: 500_000_000,
                },
                ..Default::default()
            }],
        };
        let mut b = Vec::new();
        m.encode(&mut b).unwrap();
        let back = JointTrajectory::decode(&b[..]).unwrap();
        assert_eq!(back, m);
        let t: msgs::JointTrajectory = (&back).into();
        assert_eq!(t.points[0].time_from_start, 1.5);
        // The velocities reach the bridge's message.
        assert_eq!(t.points[0].velocities, vec![0.0, 0.25, 0.0, 0.0, 0.0, -0.5]);
    }
}
