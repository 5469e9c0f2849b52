//! The ROS 2 message and service types the node uses (CDR via serde, field order exactly as in
//! the ROS 2 `.msg` definitions), and the conversions to and from the flavour-independent
//! [`crate::msgs`].
//!
//! To add a message: its struct here (fields in `.msg` order), a conversion to [`crate::msgs`]
//! if the node takes it in, and its topic in the node's table ([`super`]).

use crate::msgs;
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds since the epoch.
    pub sec: i32,
    /// Nanoseconds, `0..1e9`.
    pub nanosec: u32,
}

/// `builtin_interfaces/msg/Duration`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RosDuration {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, `0..1e9`.
    pub nanosec: u32,
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Stamp.
    pub stamp: Time,
    /// Frame.
    pub frame_id: String,
}

/// `std_msgs/msg/String`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}

/// `sensor_msgs/msg/JointState`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions (rad).
    pub position: Vec<f64>,
    /// Velocities (rad/s).
    pub velocity: Vec<f64>,
    /// Efforts (empty: not measured).
    pub effort: Vec<f64>,
}

/// `armlab_msgs/msg/RobotState`: CPR's `/robot_state` content.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    /// Header.
    pub header: Header,
    /// Speed override `0..1`.
    pub override_factor: f64,
    /// Status flags (see [`RobotState::flags`](crate::backend::RobotState::flags)).
    pub status_flags: u32,
}

/// `control_msgs/msg/JointJog`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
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

/// `trajectory_msgs/msg/JointTrajectoryPoint`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Positions (rad).
    pub positions: Vec<f64>,
    /// Velocities (rad/s, one per joint name or none; see `msgs::JointTrajectoryPoint`).
    pub velocities: Vec<f64>,
    /// Accelerations (ignored).
    pub accelerations: Vec<f64>,
    /// Efforts (ignored).
    pub effort: Vec<f64>,
    /// Time from the start of the trajectory.
    pub time_from_start: RosDuration,
}

/// `trajectory_msgs/msg/JointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// Points.
    pub points: Vec<JointTrajectoryPoint>,
}

/// `geometry_msgs/msg/Point`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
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

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Header.
    pub header: Header,
    /// Pose.
    pub pose: Pose,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation (m).
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Header (`frame_id`: the parent link).
    pub header: Header,
    /// The child link.
    pub child_frame_id: String,
    /// The child's pose in the parent.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

/// `std_srvs/srv/Trigger` request: no fields; ROS 2's IDL gives an empty structure this one
/// placeholder byte.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TriggerRequest {
    /// Always 0.
    pub structure_needs_at_least_one_member: u8,
}

/// `std_srvs/srv/Trigger` response, also `armlab_msgs/srv/RobotCommand`'s.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// Carried out.
    pub success: bool,
    /// What was done, or why not.
    pub message: String,
}

/// `armlab_msgs/srv/RobotCommand` request.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotCommandRequest {
    /// A `/robot_command` text.
    pub command: String,
}

impl ros2_client::Message for TriggerRequest {}
impl ros2_client::Message for TriggerResponse {}
impl ros2_client::Message for RobotCommandRequest {}

impl From<msgs::ServiceReply> for TriggerResponse {
    fn from(r: msgs::ServiceReply) -> Self {
        TriggerResponse {
            success: r.success,
            message: r.message,
        }
    }
}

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
                        + f64::from(p.time_from_start.nanosec) * 1e-9,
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

pub(super) fn tf_message(ts: &[crate::tf::Transform], stamp: Time) -> TfMessage {
    TfMessage {
        transforms: ts
            .iter()
            .map(|t| TransformStamped {
                header: Header {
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

pub(super) fn now_stamp() -> Time {
    to_stamp(std::time::SystemTime::now())
}

pub(super) fn to_stamp(t: std::time::SystemTime) -> Time {
    let d = t.duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    Time {
        sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX),
        nanosec: d.subsec_nanos(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectory_velocities_reach_the_bridge_message() {
        let m = JointTrajectory {
            joint_names: vec!["joint1".into()],
            points: vec![JointTrajectoryPoint {
                positions: vec![0.1],
                velocities: vec![-0.25],
                time_from_start: RosDuration {
                    sec: 2,
                    nanosec: 250_000_000,
                },
                ..Default::default()
            }],
            ..Default::default()
        };
        let t: msgs::JointTrajectory = (&m).into();
        assert_eq!(t.points[0].velocities, vec![-0.25]);
        assert_eq!(t.points[0].positions, vec![0.1]);
        assert_eq!(t.points[0].time_from_start, 2.25);
    }
}
