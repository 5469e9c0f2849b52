//! The messages the bridge understands, independent of the ROS flavour.
//!
//! The ROS 2 ([`crate::ros2`]) and ROS 1 ([`crate::ros1`]) nodes decode their wire types into
//! these and hand them to the [`Bridge`](crate::bridge::Bridge); headers (stamps, sequence
//! numbers) are dropped on the way in, except the pose goal's `frame_id`.

/// `control_msgs/JointJog`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointJog {
    /// Joint names, a subset of `joint1`..`joint6`, each at most once.
    pub joint_names: Vec<String>,
    /// Relative displacements (rad), one per name, or empty.
    pub displacements: Vec<f64>,
    /// Velocities as fractions `-1..=1` of each joint's maximum (CPR's convention), one per name,
    /// or empty.
    pub velocities: Vec<f64>,
    /// How long to hold the velocities (s); `0` means the bridge's default hold.
    pub duration: f64,
}

/// One `trajectory_msgs/JointTrajectoryPoint` (only what the bridge uses).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointTrajectoryPoint {
    /// Positions (rad), one per joint name of the trajectory.
    pub positions: Vec<f64>,
    /// Velocities (rad/s), one per joint name, or empty. Given at every point, the arm follows
    /// the cubic Hermite spline through the points with these velocities (armlab-robot's
    /// `driver::JointPath`); empty at every point, straight lines between the points.
    pub velocities: Vec<f64>,
    /// Time from the start of the trajectory (s).
    pub time_from_start: f64,
}

/// `trajectory_msgs/JointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct JointTrajectory {
    /// Joint names: all of `joint1`..`joint6`, in any order.
    pub joint_names: Vec<String>,
    /// The points, with strictly increasing times.
    pub points: Vec<JointTrajectoryPoint>,
}

/// `geometry_msgs/PoseStamped` as a goal for the end effector (`link6`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoseGoal {
    /// The frame the pose is given in: empty or the model's base (`base_link`).
    pub frame_id: String,
    /// Position (m).
    pub position: [f64; 3],
    /// Orientation quaternion `[x, y, z, w]` (ROS order), unit norm.
    pub orientation: [f64; 4],
}

/// A service call, independent of the ROS flavour.
#[derive(Debug, Clone, PartialEq)]
pub enum ServiceCall {
    /// A `std_srvs/Trigger` service that runs one driver command (`/enable`, `/stop`, ...; see
    /// [`TRIGGER_SERVICES`](crate::bridge::TRIGGER_SERVICES)).
    Trigger(crate::backend::DriverCommand),
    /// The `armlab_msgs/RobotCommand` service (`/RobotCommand`): a command text as on the
    /// `/robot_command` topic (see [`parse_command`](crate::bridge::parse_command)).
    Command(String),
}

/// The answer to a [`ServiceCall`]: the response of `std_srvs/Trigger` and of
/// `armlab_msgs/RobotCommand` (`bool success`, `string message`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ServiceReply {
    /// The command was carried out.
    pub success: bool,
    /// What was done, or why it was refused (the same text as on `/bridge_log`).
    pub message: String,
}

/// Any incoming request, as the nodes queue them for the [`Bridge`](crate::bridge::Bridge).
#[derive(Debug, Clone, PartialEq)]
pub enum Request {
    /// `/JointJog`.
    Jog(JointJog),
    /// `/joint_trajectory`.
    Trajectory(JointTrajectory),
    /// `/pose_goal`.
    Pose(PoseGoal),
    /// `/robot_command` (topic).
    Command(String),
    /// A service call.
    Service(ServiceCall),
}
