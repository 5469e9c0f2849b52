"""Kinematics, batches and inverse kinematics of armlab's Python module, checked by identities."""

import math

import numpy as np
import pytest

import armlab


def test_mover6_description(mover6):
    assert mover6.joint_names == [f"joint{i}" for i in range(1, 7)]
    assert mover6.body_names == [f"link{i}" for i in range(1, 7)]
    assert mover6.base_name == "base_link"
    # The real arm's driver limits (lab.md): joint 1 is +-130 degrees, joint 2 -50..60.
    assert mover6.lower_limits.dtype == np.float64 and mover6.lower_limits.shape == (6,)
    assert mover6.lower_limits[0] == pytest.approx(math.radians(-130))
    assert mover6.upper_limits[1] == pytest.approx(math.radians(60))


def test_home_transform_from_the_urdf_geometry(mover6):
    # Hand derivation from lab.md's table: at home the upper arm points up (0.130 + 0.0625 +
    # 0.190 = 0.3825), joint3's pitch of pi/2 turns the forearm forward: 0.29 + 0.055 along x,
    # and the 0.06 offset along the turned -x lifts it: z = 0.4425.
    T = mover6.get_transform(mover6.home_configuration(), "link6")
    assert T.shape == (4, 4) and T.dtype == np.float64 and T.flags["C_CONTIGUOUS"]
    np.testing.assert_allclose(T[:3, 3], [0.345, 0.0, 0.4425], atol=1e-9)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1], atol=0)


def test_get_transform_target_frame_is_the_quotient(mover6):
    q = mover6.random_configuration(seed=3)
    T6 = mover6.get_transform(q, "link6")
    T2 = mover6.get_transform(q, "link2")
    np.testing.assert_allclose(mover6.get_transform(q, "link6", "link2"), np.linalg.inv(T2) @ T6, atol=1e-12)


def test_random_configuration_is_seeded_and_within_limits(mover6):
    a = mover6.random_configuration(seed=5)
    assert np.array_equal(a, mover6.random_configuration(seed=5))
    assert not np.array_equal(a, mover6.random_configuration(seed=6))
    assert np.all(a >= mover6.lower_limits) and np.all(a <= mover6.upper_limits)
    assert mover6.random_configuration().shape == (6,)


def test_jacobian_matches_finite_differences(mover6):
    # Angular rows first: w = J[:3] qdot; v = J[3:] qdot, the velocity of link6's origin.
    q = mover6.random_configuration(seed=2)
    J = mover6.geometric_jacobian(q, "link6")
    assert J.shape == (6, 6)
    h = 1e-6
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        Tp, Tm = mover6.get_transform(q + dq, "link6"), mover6.get_transform(q - dq, "link6")
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ mover6.get_transform(q, "link6")[:3, :3].T
        w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        np.testing.assert_allclose(J[3:, k], v, atol=1e-8)
        np.testing.assert_allclose(J[:3, k], w, atol=1e-8)


def test_fk_many_equals_one_by_one(mover6):
    rng = np.random.default_rng(1)
    Q = rng.uniform(mover6.lower_limits, mover6.upper_limits, size=(257, 6))
    Ts = mover6.fk_many(Q, "link6")
    assert Ts.shape == (257, 4, 4) and Ts.dtype == np.float64 and Ts.flags["C_CONTIGUOUS"]
    for i in range(len(Q)):
        assert np.array_equal(Ts[i], mover6.get_transform(Q[i], "link6"))
    rel = mover6.fk_many(Q[:10], "link6", "link3")
    for i in range(10):
        assert np.array_equal(rel[i], mover6.get_transform(Q[i], "link6", "link3"))
    assert mover6.fk_many(np.zeros((0, 6)), "link6").shape == (0, 4, 4)


LAB_WEIGHTS = [0.25, 0.25, 0.25, 1, 1, 1]


@pytest.mark.parametrize("solver", ["bfgs", "lm", "analytic"])
def test_ik_round_trip_verified_by_fk(mover6, solver):
    q_true = mover6.random_configuration(seed=4)
    T = mover6.get_transform(q_true, "link6")
    q, info = mover6.inverse_kinematics("link6", T, weights=LAB_WEIGHTS,
                                        initial_guess=mover6.home_configuration(), solver=solver)
    assert set(info) >= {"status", "pose_error_norm", "iterations", "num_random_restarts", "exit_flag"}
    assert info["status"] == "success"
    assert q.shape == (6,)
    np.testing.assert_allclose(mover6.get_transform(q, "link6"), T, atol=1e-5)
    assert np.all(q >= mover6.lower_limits - 1e-12) and np.all(q <= mover6.upper_limits + 1e-12)
    if solver == "analytic":
        assert info["branch"] is not None


def test_ik_unreachable_is_best_available(mover6):
    T = armlab.trvec2tform([5.0, 0.0, 0.0])
    q, info = mover6.inverse_kinematics("link6", T, max_time=0.05)
    assert info["status"] == "best available"
    assert info["pose_error_norm"] > 1.0


def test_inverse_kinematics_all_branches_reach_the_pose(mover6):
    q_true = mover6.random_configuration(seed=8)
    T = mover6.get_transform(q_true, "link6")
    sols = mover6.inverse_kinematics_all("link6", T, include_outside_limits=True)
    assert 1 <= len(sols) <= 8
    names = [b for _, b in sols]
    assert len(set(names)) == len(names)
    for q, branch in sols:
        assert "shoulder" in branch and "elbow" in branch and "wrist" in branch
        np.testing.assert_allclose(mover6.get_transform(q, "link6"), T, atol=1e-9)
    within = mover6.inverse_kinematics_all("link6", T)
    assert len(within) <= len(sols)
    # The configuration it came from is one of the branches.
    assert any(np.allclose(np.mod(q - q_true + np.pi, 2 * np.pi) - np.pi, 0, atol=1e-7) for q, _ in sols)


def test_ik_many_equals_one_by_one(mover6):
    Q = np.array([mover6.random_configuration(seed=s) for s in range(40)])
    Ts = mover6.fk_many(Q, "link6")
    for solver in ["bfgs", "analytic"]:
        Qs, infos = mover6.ik_many("link6", Ts, weights=LAB_WEIGHTS, solver=solver)
        assert Qs.shape == (40, 6)
        assert len(infos["status"]) == 40 and infos["pose_error_norm"].shape == (40,)
        np.testing.assert_allclose(mover6.fk_many(Qs, "link6")[infos["success"]], Ts[infos["success"]], atol=1e-5)
        assert infos["success"].mean() > 0.9
        for i in range(0, 40, 7):
            q, info = mover6.inverse_kinematics("link6", Ts[i], weights=LAB_WEIGHTS, solver=solver)
            np.testing.assert_allclose(Qs[i], q, atol=0)
            assert infos["status"][i] == info["status"]
            assert infos["iterations"][i] == info["iterations"]
    # One guess per target: starting at the answer is success at once.
    Qs, infos = mover6.ik_many("link6", Ts, initial_guess=Q)
    assert all(s == "success" for s in infos["status"])
    np.testing.assert_allclose(Qs, Q, atol=1e-6)


def test_batch_on_example_robot_data_arms(arm_urdf):
    arm_urdf, body = arm_urdf
    robot = armlab.load(arm_urdf)
    n = len(robot.joint_names)
    Q = np.array([robot.random_configuration(seed=s) for s in range(20)])
    Ts = robot.fk_many(Q, body)
    for i in range(20):
        assert np.array_equal(Ts[i], robot.get_transform(Q[i], body))
    Qs, infos = robot.ik_many(body, Ts, weights=[1, 1, 1, 1, 1, 1])
    assert Qs.shape == (20, n)
    ok = infos["success"]
    np.testing.assert_allclose(robot.fk_many(Qs, body)[ok], Ts[ok], atol=1e-5)


def test_batches_give_the_same_rows_on_any_number_of_threads(mover6):
    Q = np.array([mover6.random_configuration(seed=s) for s in range(101)])
    one = mover6.fk_many(Q, "link6", threads=1)
    assert np.array_equal(one, mover6.fk_many(Q, "link6", threads=2))
    assert np.array_equal(one, mover6.fk_many(Q, "link6", threads=3))
    Q1, i1 = mover6.ik_many("link6", one[:30], threads=1, seed=4)
    Q2, i2 = mover6.ik_many("link6", one[:30], threads=2, seed=4)
    assert np.array_equal(Q1, Q2) and np.array_equal(i1["iterations"], i2["iterations"])
    assert i1["branch"] == [None] * 30
    for bad in (0, 10**6):
        with pytest.raises(armlab.InputError, match="threads: expected 1 to 256"):
            mover6.fk_many(Q, "link6", threads=bad)


def test_ik_many_infos_rows_are_single_infos(mover6):
    Q = np.array([mover6.random_configuration(seed=s) for s in range(5)])
    Ts = mover6.fk_many(Q, "link6")
    Qs, infos = mover6.ik_many("link6", Ts, solver="analytic")
    assert set(infos) == {"status", "success", "pose_error_norm", "iterations", "num_random_restarts",
                          "exit_flag", "branch"}
    assert all(len(v) == 5 for v in infos.values())
    for i in range(5):
        row = {k: v[i] for k, v in infos.items()}
        _, info = mover6.inverse_kinematics("link6", Ts[i], solver="analytic")
        assert row["branch"] == info["branch"] and row["status"] == info["status"]
        assert row["exit_flag"] == info["exit_flag"]


def test_ik_options_are_checked_by_name_and_type(mover6):
    T = mover6.get_transform(mover6.home_configuration(), "link6")
    with pytest.raises(armlab.InputError, match="unknown option 'max_iter'"):
        mover6.inverse_kinematics("link6", T, max_iter=3)
    with pytest.raises(armlab.InputError, match="max_iterations: expected an int >= 1"):
        mover6.ik_many("link6", T[None], max_iterations="many")
    with pytest.raises(armlab.InputError, match="enforce_joint_limits: expected a bool"):
        mover6.inverse_kinematics("link6", T, enforce_joint_limits=1)
