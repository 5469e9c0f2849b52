"""ROS 2 peer for armlab's bridge node, written against Eclipse Cyclone DDS (PyPI `cyclonedds`).

No ROS 2 installation: the ROS 2 message types are declared here as IDL structs with the DDS type
names ROS 2 uses (`pkg::msg::dds_::Type_`), on the DDS topics ROS 2 uses (`rt/<name>`), plain CDR.

Run by crates/armlab-cli/tests/suite/ros.rs inside a network namespace; prints one JSON object per
check on stdout and exits 0 only if every check passed. Argument: the DDS domain id.
"""

import json
import math
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Qos, Policy
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
import cyclonedds.idl.annotations as annotate
from cyclonedds.idl.types import float64, int32, int64, sequence, uint8, uint32, uint64
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
@annotate.final
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
@annotate.final
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
@annotate.final
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str


@dataclass
@annotate.final
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


@dataclass
@annotate.final
class RobotState(IdlStruct, typename="armlab_msgs::msg::dds_::RobotState_"):
    header: Header
    override_factor: float64
    status_flags: uint32


@dataclass
@annotate.final
class JointJog(IdlStruct, typename="control_msgs::msg::dds_::JointJog_"):
    header: Header
    joint_names: sequence[str]
    displacements: sequence[float64]
    velocities: sequence[float64]
    duration: float64


@dataclass
@annotate.final
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
@annotate.final
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
@annotate.final
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
@annotate.final
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
@annotate.final
class Transform(IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
    translation: Vector3
    rotation: Quaternion


@dataclass
@annotate.final
class TransformStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
    header: Header
    child_frame_id: str
    transform: Transform


@dataclass
@annotate.final
class TFMessage(IdlStruct, typename="tf2_msgs::msg::dds_::TFMessage_"):
    transforms: sequence[TransformStamped]


# Services as rmw_cyclonedds maps them: request on `rq/<name>Request`, reply on
# `rr/<name>Reply`, each sample prefixed by rmw_cyclonedds's request header
# (`uint64 guid; int64 seq`: the client's id and its request counter), which the server copies
# into the reply so that the client can match it.
@dataclass
@annotate.final
class TriggerRequest(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Request_"):
    guid: uint64
    seq: int64
    structure_needs_at_least_one_member: uint8


@dataclass
@annotate.final
class TriggerResponse(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Response_"):
    guid: uint64
    seq: int64
    success: bool
    message: str


@dataclass
@annotate.final
class RobotCommandRequest(IdlStruct, typename="armlab_msgs::srv::dds_::RobotCommand_Request_"):
    guid: uint64
    seq: int64
    command: str


@dataclass
@annotate.final
class RobotCommandResponse(IdlStruct, typename="armlab_msgs::srv::dds_::RobotCommand_Response_"):
    guid: uint64
    seq: int64
    success: bool
    message: str


CDR = Policy.DataRepresentation(use_cdrv0_representation=True)
RELIABLE = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10), CDR)
LATCHED = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(1),
    CDR,
)
NAMES = ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]
FAILED = []


def report(name, ok, **detail):
    print(json.dumps({"check": name, "ok": bool(ok), **detail}), flush=True)
    if not ok:
        FAILED.append(name)


def stamp():
    t = time.time()
    return Header(Time(int(t), int((t % 1) * 1e9)), "")


def main():
    domain = int(sys.argv[1])
    dp = DomainParticipant(domain)

    def topic(name, ty):
        return Topic(dp, "rt/" + name, ty)

    js_reader = DataReader(dp, topic("joint_states", JointState), qos=RELIABLE)
    rs_reader = DataReader(dp, topic("robot_state", RobotState), qos=RELIABLE)
    log_reader = DataReader(dp, topic("bridge_log", String), qos=RELIABLE)
    desc_reader = DataReader(dp, topic("robot_description", String), qos=LATCHED)
    cmd_writer = DataWriter(dp, topic("robot_command", String), qos=RELIABLE)
    jog_writer = DataWriter(dp, topic("JointJog", JointJog), qos=RELIABLE)
    pose_writer = DataWriter(dp, topic("pose_goal", PoseStamped), qos=RELIABLE)

    logs = []
    state = {"js": None, "rs": None}

    def pump(seconds):
        """Read everything for `seconds`, keeping the latest joint state and robot state."""
        end = time.time() + seconds
        while True:
            for s in js_reader.take(N=100):
                state["js"] = s
                if len(s.name) == 0 or len(s.position) != 6 or len(s.velocity) != 6:
                    report("no_empty_joint_states", False, names=list(s.name))
            for s in rs_reader.take(N=100):
                state["rs"] = s
            for s in log_reader.take(N=100):
                logs.append(s.data)
            if time.time() >= end:
                return
            time.sleep(0.02)

    def wait_for(pred, seconds):
        end = time.time() + seconds
        while time.time() < end:
            pump(0.1)
            if pred():
                return True
        return False

    def wait_matched(writer, seconds=15):
        end = time.time() + seconds
        while time.time() < end:
            if len(writer.get_matched_subscriptions()) > 0:
                return True
            time.sleep(0.1)
        return False

    # 1. /joint_states arrives, well formed and stamped.
    ok = wait_for(lambda: state["js"] is not None, 30)
    report("joint_states_received", ok)
    if not ok:
        return
    js = state["js"]
    report(
        "joint_states_well_formed",
        list(js.name) == NAMES and len(js.position) == 6 and len(js.velocity) == 6
        and js.header.stamp.sec > 1_600_000_000,
        names=list(js.name),
        stamp=js.header.stamp.sec,
    )

    # 2. The robot description is latched (transient local): a late reader gets it.
    desc = []
    end = time.time() + 10
    while time.time() < end and not desc:
        desc = [s.data for s in desc_reader.take(N=1)]
        time.sleep(0.1)
    report(
        "robot_description_latched",
        bool(desc) and '<robot name="mover6">' in desc[0] and desc[0].count("<joint ") == 6,
    )

    # 3. Commands over /robot_command: connect, enable -> status flags say connected + enabled.
    report("command_writer_matched", wait_matched(cmd_writer))
    for c in ["connect", "enable"]:
        cmd_writer.write(String(c))
    ok = wait_for(
        lambda: state["rs"] is not None
        and (state["rs"].status_flags & 0x100) == 0
        and (state["rs"].status_flags & 0x200) != 0,
        10,
    )
    report("enabled_by_command", ok, flags=state["rs"].status_flags if state["rs"] else None)

    # 3b. The same commands as services (std_srvs/Trigger, armlab_msgs/RobotCommand).
    guid = 0x1234_5678_9ABC_DEF0
    seq = [0]
    clients = {}

    def call(name, req_type, resp_type, **fields):
        if name not in clients:
            w = DataWriter(dp, Topic(dp, "rq/" + name + "Request", req_type), qos=RELIABLE)
            r = DataReader(dp, Topic(dp, "rr/" + name + "Reply", resp_type), qos=RELIABLE)
            # The reply reader must be matched too, or the reply is lost.
            end = time.time() + 15
            while time.time() < end and not (
                w.get_matched_subscriptions() and r.get_matched_publications()
            ):
                time.sleep(0.1)
            clients[name] = (w, r)
        w, r = clients[name]
        # Our reply reader being matched does not mean the node's reply writer has matched it
        # yet (discovery runs both ways, at its own pace), and a reply written before that is
        # lost: RustDDS's writers cannot wait for a match (no get_matched_subscriptions). So,
        # like a careful ROS 2 client, ask again (a new sequence number) if no reply comes
        # within 2 s; every command here is idempotent.
        for _attempt in range(5):
            seq[0] += 1
            w.write(req_type(guid=guid, seq=seq[0], **fields))
            end = time.time() + 2
            while time.time() < end:
                for rep in r.take(N=10):
                    if rep.guid == guid and rep.seq == seq[0]:
                        return rep
                pump(0.05)
        return None

    def trigger(name):
        return call(name, TriggerRequest, TriggerResponse, structure_needs_at_least_one_member=0)

    def command(text):
        return call("RobotCommand", RobotCommandRequest, RobotCommandResponse, command=text)

    def flags():
        pump(0.3)
        return state["rs"].status_flags

    rep = trigger("disable")
    report(
        "disable_service",
        rep is not None and rep.success and rep.message == "command Disable done"
        and wait_for(lambda: (state["rs"].status_flags & 0x200) == 0, 5),
        reply=repr(rep),
        flags=flags(),
    )
    rep = trigger("enable")
    report(
        "enable_service",
        rep is not None and rep.success
        and wait_for(lambda: (state["rs"].status_flags & 0x200) != 0, 5),
        reply=repr(rep),
        flags=flags(),
    )
    rep = command("override 0.5")
    ok = rep is not None and rep.success and wait_for(
        lambda: state["rs"].override_factor == 0.5, 5)
    rep2 = command("override 2")
    pump(0.3)
    ok2 = (rep2 is not None and not rep2.success and "override must be in 0..1" in rep2.message
           and state["rs"].override_factor == 0.5)
    rep3 = command("5 0.25")  # CPR's id 5 = override; back to the default for the jog below
    ok3 = rep3 is not None and rep3.success and wait_for(
        lambda: state["rs"].override_factor == 0.25, 5)
    report("robot_command_service", ok and ok2 and ok3,
           replies=[repr(rep), repr(rep2), repr(rep3)])

    report("jog_writer_matched", wait_matched(jog_writer))
    pump(0.5)
    q0 = list(state["js"].position)

    # 4. Bad jogs: ignored with a reason, the arm does not move.
    bad = [
        JointJog(stamp(), ["joint1", "elbow"], [], [0.5, 0.5], 0.0),
        JointJog(stamp(), ["joint1", "joint2"], [], [0.5], 0.0),
        JointJog(stamp(), ["joint1"], [], [float("nan")], 0.0),
    ]
    for m in bad:
        jog_writer.write(m)
    wait_for(lambda: sum("ignored: JointJog" in l for l in logs) >= 3, 5)
    pump(0.5)
    q_bad = list(state["js"].position)
    reasons = [l for l in logs if "ignored: JointJog" in l]
    report(
        "bad_jogs_ignored_with_reason",
        len(reasons) == 3
        and any("unknown joint name" in r for r in reasons)
        and any("values for 2 joint names" in r for r in reasons)
        and any("not finite" in r for r in reasons)
        and q_bad == q0,
        reasons=reasons,
    )

    # 5. A good jog: joint1 at full stick for 1 s. Expected motion, independently:
    # 1.0 * 30 deg/s (joint1 max) * 0.25 (default override) * 1 s = 7.5 deg.
    jog_writer.write(JointJog(stamp(), ["joint1"], [], [1.0], 1.0))
    moving_v = []

    def moved():
        v = state["js"].velocity[0]
        if abs(v) > 1e-6:
            moving_v.append(v)
        return abs(state["js"].position[0] - q0[0] - math.radians(7.5)) < 1e-6

    ok = wait_for(moved, 10)
    pump(0.5)
    q1 = list(state["js"].position)
    report(
        "jog_moves_joint1_by_7_5_deg",
        ok and abs(q1[0] - q0[0] - math.radians(7.5)) < 1e-6 and q1[1:] == q0[1:],
        dq_deg=math.degrees(q1[0] - q0[0]),
    )
    # While moving, the reported velocity is 7.5 deg/s.
    report(
        "jog_velocity_reported",
        any(abs(v - math.radians(7.5)) < 1e-6 for v in moving_v),
        velocities=moving_v[:5],
    )

    # 6. Pose goals (argv[2]: x,y,z,qx,qy,qz,qw, reachable by construction). First one
    # 2 m away: ignored as unreachable, no motion. Then the reachable one: the arm moves and
    # settles; the test checks FK of the final joints against the goal.
    report("pose_writer_matched", wait_matched(pose_writer))
    x, y, z, qx, qy, qz, qw = [float(v) for v in sys.argv[2].split(",")]
    n_before = len(logs)
    q_before = list(state["js"].position)
    pose_writer.write(
        PoseStamped(Header(Time(0, 0), "base_link"),
                    Pose(Point(2.0, 0.0, 0.5), Quaternion(0.0, 0.0, 0.0, 1.0)))
    )
    wait_for(lambda: any("pose goal" in l for l in logs[n_before:]), 5)
    pump(0.5)
    unreachable = [l for l in logs[n_before:] if "pose goal" in l]
    report(
        "unreachable_pose_ignored",
        any("ignored: pose goal: unreachable" in l for l in unreachable)
        and list(state["js"].position) == q_before,
        logs=unreachable,
    )
    n_before = len(logs)
    pose_writer.write(
        PoseStamped(Header(Time(0, 0), "base_link"),
                    Pose(Point(x, y, z), Quaternion(qx, qy, qz, qw)))
    )
    ok = wait_for(lambda: any("IK solution" in l for l in logs[n_before:]), 5)
    report("pose_goal_accepted", ok, logs=logs[n_before:])
    # Wait until it has moved and come to rest.
    def settled():
        js = state["js"]
        return js.position != q_before and all(abs(v) < 1e-9 for v in js.velocity)
    ok = wait_for(settled, 30)
    pump(0.3)
    report("pose_goal_moved_and_settled", ok and settled())
    print(json.dumps({"q_after_pose": list(state["js"].position)}), flush=True)

    # 7. /tf at this rest position: one TFMessage, each link in its parent (the test checks
    # the numbers against armlab's FK of q_after_pose).
    tf_reader = DataReader(dp, topic("tf", TFMessage), qos=RELIABLE)
    msg = None
    end = time.time() + 10
    while time.time() < end and msg is None:
        for m in tf_reader.take(N=10):
            msg = m
        time.sleep(0.05)
    rows = []
    if msg is not None:
        for t in msg.transforms:
            tr, r = t.transform.translation, t.transform.rotation
            rows.append([t.header.frame_id, t.child_frame_id,
                         [tr.x, tr.y, tr.z, r.x, r.y, r.z, r.w]])
    report("tf_received", len(rows) == 6, links=[r[1] for r in rows])
    print(json.dumps({"tf": rows}), flush=True)


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # report, do not hang
        report("exception", False, error=repr(e))
    print(json.dumps({"failed": FAILED}), flush=True)
    sys.exit(1 if FAILED else 0)
