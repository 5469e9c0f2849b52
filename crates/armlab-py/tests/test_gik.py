"""Generalized IK from Python: every answer checked by forward kinematics, not by the solver's report."""

import math

import numpy as np
import pytest

import armlab


def angle_between(a, b):
    c = np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return math.acos(max(-1.0, min(1.0, c)))


def rotation_angle(Ra, Rb):
    return math.acos(max(-1.0, min(1.0, (np.trace(Ra.T @ Rb) - 1) / 2)))


def test_aiming_in_a_box_dicts_and_objects_agree(mover6):
    point, tol = [0.6, 0.0, 0.1], 0.01
    box = [[0.2, 0.3], [-0.1, 0.1], [0.3, 0.5]]
    dicts = [
        {"type": "aiming", "end_effector": "link6", "target_point": point, "angular_tolerance": tol},
        {"type": "cartesian_bounds", "end_effector": "link6", "bounds": box},
    ]
    objs = [
        armlab.ConstraintAiming("link6", target_point=point, angular_tolerance=tol),
        armlab.ConstraintCartesianBounds("link6", bounds=box),
    ]
    q, info = mover6.generalized_inverse_kinematics(dicts, initial_guess=mover6.home_configuration())
    assert q.shape == (6,) and q.dtype == np.float64
    assert info["status"] == "success"
    assert [v["type"] for v in info["constraint_violations"]] == ["aiming", "cartesian_bounds"]
    T = mover6.get_transform(q, "link6")
    p, z = T[:3, 3], T[:3, 2]
    assert angle_between(z, np.array(point) - p) <= tol + 1e-6
    assert all(lo - 1e-7 <= x <= hi + 1e-7 for x, (lo, hi) in zip(p, box))
    q2, info2 = mover6.generalized_inverse_kinematics(objs)
    np.testing.assert_array_equal(q, q2)
    assert info2["iterations"] == info["iterations"]
    assert objs[0].to_dict() == dicts[0]


@pytest.mark.parametrize("solver", ["bfgs", "lm"])
def test_pose_target_reaches_the_pose(mover6, solver):
    T = mover6.get_transform(mover6.random_configuration(seed=11), "link6")
    q, info = mover6.generalized_inverse_kinematics(
        [{"type": "pose_target", "end_effector": "link6", "target_transform": T}], solver=solver)
    assert info["status"] == "success"
    np.testing.assert_allclose(mover6.get_transform(q, "link6"), T, atol=1e-5)


def test_position_orientation_and_distance_relative_to_a_reference_body(mover6):
    q_true = mover6.random_configuration(seed=5)
    T_rel = mover6.get_transform(q_true, "link6", "link2")
    target_p = T_rel[:3, 3].copy()  # a column view is strided: refused, as every input
    R = mover6.get_transform(q_true, "link6")[:3, :3]
    # [w x y z] of R, from the trace (R's angle is below pi for this seed).
    w = math.sqrt(max(0.0, 1 + np.trace(R))) / 2
    quat = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)]
    cs = [
        armlab.ConstraintPositionTarget("link6", reference_body="link2", target_position=target_p,
                                        position_tolerance=0.002),
        armlab.ConstraintOrientationTarget("link6", target_orientation=quat),
        armlab.ConstraintDistanceBounds("link6", reference_body="base_link", bounds=[0.0, 0.6]),
    ]
    q, info = mover6.generalized_inverse_kinematics(cs, seed=3)
    assert info["status"] == "success", info
    p = mover6.get_transform(q, "link6", "link2")[:3, 3]
    assert np.linalg.norm(p - target_p) <= 0.002 + 1e-6
    assert rotation_angle(mover6.get_transform(q, "link6")[:3, :3], R) < 1e-5
    assert np.linalg.norm(mover6.get_transform(q, "link6")[:3, 3]) <= 0.6 + 1e-6


def test_joint_bounds_are_kept(mover6):
    lo = mover6.lower_limits.copy()
    hi = mover6.upper_limits.copy()
    lo[0], hi[0] = 0.3, 0.5
    T = mover6.get_transform(mover6.random_configuration(seed=2), "link6")
    jb = armlab.ConstraintJointBounds(np.stack([lo, hi], axis=1))
    q, info = mover6.generalized_inverse_kinematics(
        [jb, {"type": "position_target", "end_effector": "link6", "target_position": T[:3, 3].copy()}])
    assert 0.3 - 1e-12 <= q[0] <= 0.5 + 1e-12
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
    if info["status"] == "success":
        np.testing.assert_allclose(mover6.get_transform(q, "link6")[:3, 3], T[:3, 3], atol=1e-5)
    assert info["constraint_violations"][0] == {"type": "joint_bounds", "violation": 0.0}


def test_constraint_objects_attributes():
    c = armlab.ConstraintAiming("link6")
    assert c.type == "aiming" and isinstance(c, armlab.Constraint)
    assert c.target_point is None  # the default
    c.target_point = [1.0, 2.0, 3.0]
    assert c.target_point == [1.0, 2.0, 3.0]
    c.target_point = None
    assert "target_point" not in c.to_dict()
    assert repr(armlab.ConstraintDistanceBounds("link6", bounds=[0, 1])).startswith("ConstraintDistanceBounds(")
    with pytest.raises(armlab.InputError, match="unknown field 'bounds'"):
        armlab.ConstraintAiming("link6", bounds=[0, 1])
    with pytest.raises(AttributeError):
        c.nonsense


@pytest.mark.parametrize("constraints, message", [
    ([], "at least one constraint"),
    ({"type": "aiming"}, "expected a list"),
    ([3], r"constraints\[0\]: expected a dict"),
    ([{"end_effector": "link6"}], r"constraints\[0\]: missing field `type`"),
    ([{"type": "aimed"}], "unknown type 'aimed'"),
    ([{"type": "aiming"}], r"constraints\[0\] \(aiming\): missing field `end_effector`"),
    ([{"type": "aiming", "end_effector": "link6", "colour": 1}], "unknown field `colour`"),
    ([{"type": "aiming", "end_effector": "link9"}], "link9"),
    ([{"type": "aiming", "end_effector": "link6", "target_point": [1, 2]}],
     r"constraints\[0\] \(aiming\), target_point: expected shape \(3,\), got \(2,\)"),
    ([{"type": "aiming", "end_effector": "link6", "target_point": np.zeros(3, dtype=np.int64)}],
     "expected dtype float64"),
    ([{"type": "aiming", "end_effector": "link6", "angular_tolerance": -1.0}], "angular_tolerance"),
    ([{"type": "pose_target", "end_effector": "link6", "target_transform": 2 * np.eye(4)}],
     r"constraints\[0\] \(pose_target\), target_transform"),
    ([{"type": "joint_bounds", "bounds": [[0, 1]]}], r"expected shape \(6, 2\)"),
    ([{"type": "position_target", "end_effector": "link6", "target_position": np.eye(4)[:3, 3]}],
     r"target_position: the array is not C-contiguous \(pass numpy.ascontiguousarray\(x\)\)"),
])
def test_bad_constraints_are_value_errors_naming_the_entry(mover6, constraints, message):
    with pytest.raises(ValueError, match=message) as e:
        mover6.generalized_inverse_kinematics(constraints)
    assert isinstance(e.value, armlab.InputError)


def test_gik_solver_and_options_are_checked(mover6):
    c = [{"type": "aiming", "end_effector": "link6", "target_point": [0.5, 0, 0]}]
    with pytest.raises(armlab.InputError):
        mover6.generalized_inverse_kinematics(c, solver="analytic")
    with pytest.raises(armlab.InputError, match="unknown option 'tolerance'"):
        mover6.generalized_inverse_kinematics(c, tolerance=1e-3)
    with pytest.raises(armlab.InputError, match=r"initial_guess: expected shape \(6,\)"):
        mover6.generalized_inverse_kinematics(c, initial_guess=[0.0, 0.0])
