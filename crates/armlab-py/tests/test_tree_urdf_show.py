"""Building trees in code (the lab's step 1 and Task 1), URDF import/export, show."""

import math
import warnings

import numpy as np
import pytest

import armlab


def rotz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


def lab_task1():
    """The lab's Task 1 planar arm, built as lab.md describes it."""
    tree = armlab.RigidBodyTree("base")
    specs = [  # body, joint, home (deg), fixed transform
        ("body1", "jnt1", 45, trans(0.25, 0.25, 0)),
        ("body2", "jnt2", 30, trans(1, 0, 0)),
        ("body3", "jnt3", 0, trans(0.6, -0.1, 0) @ rotz(-math.pi / 2)),
        ("body4", "jnt4", 45, trans(1, 0, 0)),
    ]
    parent = "base"
    for body_name, joint_name, home, T in specs:
        body = armlab.RigidBody(body_name)
        jnt = armlab.Joint(joint_name, "revolute")
        jnt.home_position = math.radians(home)
        jnt.set_fixed_transform(T)
        body.joint = jnt
        tree.add_body(body, parent)
        parent = body_name
    ee = armlab.RigidBody("endeffector")
    tree.add_body(ee, "body4")
    return tree


def test_task1_tree_matches_the_builtin_and_the_hand_product():
    tree = lab_task1()
    assert tree.body_names == ["body1", "body2", "body3", "body4", "endeffector"]
    robot = tree.compile()
    builtin = armlab.load("lab-task1")
    q = robot.home_configuration()
    np.testing.assert_allclose(q, np.radians([45, 30, 0, 45]))
    T = robot.get_transform(q, "endeffector")
    np.testing.assert_allclose(T, builtin.get_transform(builtin.home_configuration(), "endeffector"), atol=1e-12)
    # The chain product by hand: each joint is its fixed transform then a rotation about z.
    expected = (trans(0.25, 0.25, 0) @ rotz(q[0]) @ trans(1, 0, 0) @ rotz(q[1])
                @ trans(0.6, -0.1, 0) @ rotz(-math.pi / 2) @ rotz(q[2]) @ trans(1, 0, 0) @ rotz(q[3]))
    np.testing.assert_allclose(T, expected, atol=1e-12)
    assert "endeffector" in tree.details()


def test_dh_and_mdh_rows():
    # A one-link DH arm: Rz(q) Tz(d) Tx(a) Rx(alpha); MDH: Tx(a) Rx(alpha) Tz(d) Rz(q).
    a, alpha, d = 0.4, math.pi / 2, 0.1
    for notation in ["dh", "mdh"]:
        tree = armlab.RigidBodyTree()
        body = armlab.RigidBody("l1")
        j = armlab.Joint("j1", "revolute")
        j.set_fixed_transform([a, alpha, d, 0.0], notation)
        body.joint = j
        tree.add_body(body, "base")
        robot = tree.compile()
        q = 0.7
        c, s, ca, sa = math.cos(q), math.sin(q), math.cos(alpha), math.sin(alpha)
        Rx = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
        if notation == "dh":
            expected = rotz(q) @ trans(0, 0, d) @ trans(a, 0, 0) @ Rx
        else:
            expected = trans(a, 0, 0) @ Rx @ trans(0, 0, d) @ rotz(q)
        np.testing.assert_allclose(robot.get_transform([q], "l1"), expected, atol=1e-12)


def test_joint_and_body_properties():
    j = armlab.Joint("j", "prismatic")
    assert j.joint_type == "prismatic" and j.position_limits == (-0.5, 0.5)
    j.axis = [0, 2, 0]
    np.testing.assert_array_equal(j.axis, [0, 1, 0])
    j.position_limits = (0.0, 1.0)
    j.home_position = 0.25
    assert j.home_position == 0.25
    assert armlab.Joint("f").axis is None
    b = armlab.RigidBody("b")
    assert b.joint.name == "b_jnt" and b.mass == 1.0
    b.mass = 2.5
    b.center_of_mass = [0.1, 0, 0]
    b.inertia = [1, 2, 3, 0, 0, 0]
    np.testing.assert_array_equal(b.inertia, [1, 2, 3, 0, 0, 0])


def test_urdf_export_import_round_trip(tmp_path, mover6):
    path = tmp_path / "m6.urdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        armlab.export_urdf(mover6, path)
    back = armlab.load(str(path))
    assert back.joint_names == mover6.joint_names
    Q = np.array([mover6.random_configuration(seed=s) for s in range(5)])
    np.testing.assert_allclose(back.fk_many(Q, "link6"), mover6.fk_many(Q, "link6"), atol=1e-12)
    tree = armlab.import_urdf(path)
    assert tree.num_bodies == 6
    text = mover6.to_urdf()
    again = armlab.import_urdf_string(text).compile()
    np.testing.assert_allclose(again.fk_many(Q, "link6"), mover6.fk_many(Q, "link6"), atol=1e-12)


@pytest.mark.parametrize("ext,magic", [("svg", b"<svg"), ("png", b"\x89PNG")])
def test_show_writes_the_file(tmp_path, mover6, ext, magic):
    out = tmp_path / f"m6.{ext}"
    Q = np.array([mover6.home_configuration(), mover6.random_configuration(seed=1)])
    assert mover6.show(out, Q, view="xz", names=True) == str(out)
    data = out.read_bytes()
    assert magic in data[:200]


def test_importer_warnings_reach_python_warnings():
    text = """<robot name="r">
  <link name="base"><inertial><mass value="2"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
</robot>"""
    with pytest.warns(UserWarning, match=r"m.urdf:\d+:\d+: .*"):
        tree = armlab.import_urdf_string(text, "m.urdf")
    assert tree.body_names == ["arm"]


XACRO_ARM = """<?xml version="1.0"?>
<robot name="xarm_test" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="reach" default="0.5"/>
  <xacro:include filename="$(find parts)/base.xacro"/>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="tip"/>
    <origin xyz="$(arg reach) 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_load_reads_xacro_with_packages_and_args_as_the_cli_does(tmp_path):
    import armlab
    import numpy as np
    parts = tmp_path / "parts"
    parts.mkdir()
    (parts / "base.xacro").write_text(
        '<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="base"/></robot>')
    f = tmp_path / "arm" / "arm.urdf.xacro"
    f.parent.mkdir()
    f.write_text(XACRO_ARM)
    robot = armlab.load(str(f), packages={"parts": str(parts)}, xacro_args={"reach": "0.75"})
    T = robot.get_transform(np.zeros(1), "tip")
    # The joint's origin is (reach, 0, 0.1) from the base: the argument, not the default.
    assert np.allclose(T[:3, 3], [0.75, 0.0, 0.1], atol=1e-15)
    tree = armlab.import_urdf(str(f), packages={"parts": str(parts)})
    assert tree.compile().get_transform(np.zeros(1), "tip")[0, 3] == 0.5
    # Without the package, $(find parts) is an error naming it, never a built-in robot.
    with pytest.raises(armlab.UrdfError, match="parts"):
        armlab.load(str(f))
    with pytest.raises(armlab.InputError, match="is not a directory"):
        armlab.load(str(f), packages={"parts": str(tmp_path / "nope")})
