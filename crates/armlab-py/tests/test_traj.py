"""Trajectories from Python, checked against SciPy (computed here, never stored) and closed forms."""

import math

import numpy as np
import pytest
from scipy.interpolate import BPoly, BSpline, CubicHermiteSpline, CubicSpline
from scipy.spatial.transform import Rotation, Slerp

import armlab

W = np.array([[0.0, 1.0, 0.5, 2.0], [0.0, -0.3, 0.2, 0.1]])  # 2 joints, 4 waypoints
TP = np.array([0.0, 1.0, 2.5, 4.0])
TS = np.linspace(-0.5, 4.5, 101)  # outside the waypoints too: the end pieces extrapolate


def check_out(*arrays, shape):
    for a in arrays:
        assert a.shape == shape and a.dtype == np.float64 and a.flags["C_CONTIGUOUS"]


def test_cubic_spline_traj_is_scipys_clamped_cubic_spline():
    v0, vf = np.array([0.2, -0.1]), np.array([0.0, 0.4])
    q, qd, qdd = armlab.cubic_spline_traj(W, TP, TS, v0, vf)
    check_out(q, qd, qdd, shape=(2, 101))
    for i in range(2):
        cs = CubicSpline(TP, W[i], bc_type=((1, v0[i]), (1, vf[i])))
        np.testing.assert_allclose(q[i], cs(TS), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(qd[i], cs(TS, 1), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(qdd[i], cs(TS, 2), rtol=1e-12, atol=1e-11)


def test_cubicpolytraj_is_the_hermite_cubic():
    V = np.array([[0.0, 0.5, -0.2, 0.0], [0.1, 0.0, 0.3, -0.2]])
    q, qd, qdd = armlab.cubicpolytraj(W, TP, TS, velocity_boundary_condition=V)
    for i in range(2):
        h = CubicHermiteSpline(TP, W[i], V[i])
        np.testing.assert_allclose(q[i], h(TS), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(qd[i], h(TS, 1), rtol=1e-12, atol=1e-12)
    # The toolbox's default: at rest at every waypoint.
    q, qd, _ = armlab.cubicpolytraj(W, TP, TP)
    np.testing.assert_allclose(q, W, atol=1e-15)
    np.testing.assert_allclose(qd, 0, atol=1e-15)


def test_quinticpolytraj_closed_form_and_scipy():
    # Rest to rest: D (10 s^3 - 15 s^4 + 6 s^5), s = t / T.
    t = np.linspace(0, 2, 21)
    q, qd, qdd = armlab.quinticpolytraj([[1.0, 4.0]], [0.0, 2.0], t)
    s, D, T = t / 2, 3.0, 2.0
    np.testing.assert_allclose(q[0], 1 + D * (10 * s**3 - 15 * s**4 + 6 * s**5), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(qd[0], D / T * (30 * s**2 - 60 * s**3 + 30 * s**4), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(qdd[0], D / T**2 * (60 * s - 180 * s**2 + 120 * s**3), rtol=1e-12, atol=1e-12)
    # Given velocities and accelerations: SciPy's quintic through position, velocity, acceleration.
    V = np.array([[0.0, 0.5, -0.2, 0.0], [0.1, 0.0, 0.3, -0.2]])
    A = np.array([[0.0, -1.0, 0.4, 0.0], [0.0, 0.2, 0.0, 0.1]])
    q, qd, qdd = armlab.quinticpolytraj(W, TP, TP[0] + (TP[-1] - TP[0]) * np.linspace(0, 1, 41),
                                        velocity_boundary_condition=V, acceleration_boundary_condition=A)
    ts = TP[0] + (TP[-1] - TP[0]) * np.linspace(0, 1, 41)
    for i in range(2):
        b = BPoly.from_derivatives(TP, np.stack([W[i], V[i], A[i]], axis=1))
        np.testing.assert_allclose(q[i], b(ts), rtol=1e-11, atol=1e-11)
        np.testing.assert_allclose(qd[i], b(ts, 1), rtol=1e-10, atol=1e-10)


def test_bsplinepolytraj_is_the_clamped_uniform_bspline():
    P = np.array([[0.0, 1.0, 3.0, 8.0, 2.0, 1.0], [1.0, 0.0, 0.5, 0.5, 2.0, 0.0]])
    t0, tf = 1.0, 3.0
    ts = np.linspace(t0, tf, 31)
    q, qd, qdd = armlab.bsplinepolytraj(P, [t0, tf], ts)
    check_out(q, qd, qdd, shape=(2, 31))
    inner = np.linspace(t0, tf, P.shape[1] - 2)[1:-1]
    knots = np.concatenate([[t0] * 4, inner, [tf] * 4])
    for i in range(2):
        b = BSpline(knots, P[i], 3)
        np.testing.assert_allclose(q[i], b(ts), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(qd[i], b(ts, 1), rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(q[:, 0], P[:, 0], atol=1e-14)
    np.testing.assert_allclose(q[:, -1], P[:, -1], atol=1e-14)


def test_trapveltraj_default_shape_closed_form():
    # Default: each segment 1 s, a third accelerating, peak speed V = 1.5 d, A = V / (1/3).
    q, qd, qdd, t = armlab.trapveltraj([[0.0, 3.0]], 31)
    check_out(q, qd, qdd, shape=(1, 31))
    np.testing.assert_allclose(t, np.linspace(0, 1, 31), atol=1e-15)
    V, Ta = 4.5, 1 / 3
    A = V / Ta
    expect = np.where(t < Ta, 0.5 * A * t**2,
                      np.where(t <= 1 - Ta, 0.5 * A * Ta**2 + V * (t - Ta), 3.0 - 0.5 * A * (1 - t) ** 2))
    np.testing.assert_allclose(q[0], expect, atol=1e-12)
    assert np.max(qd) == pytest.approx(V)


def test_trapveltraj_peak_velocity_and_acceleration():
    # V and A given: Ta = V/A, T = d/V + V/A for each row and segment.
    q, qd, qdd, t = armlab.trapveltraj([[0.0, 2.0], [0.0, -1.0]], 201, peak_velocity=1.0, acceleration=np.array([2.0, 4.0]))
    assert t[-1] == pytest.approx(2.0 / 1.0 + 1.0 / 2.0)  # the slower row
    assert np.max(np.abs(qd)) == pytest.approx(1.0)
    np.testing.assert_allclose(q[:, -1], [2.0, -1.0], atol=1e-12)
    with pytest.raises(armlab.InputError, match="segment 1, row 1"):
        armlab.trapveltraj([[0.0, 1.0]], 10, peak_velocity=3.0, acceleration=1.0)
    with pytest.raises(armlab.InputError, match="expected a number or an array, got a bool"):
        armlab.trapveltraj([[0.0, 1.0]], 10, end_time=True)


def test_rottraj_is_scipys_slerp():
    R0 = Rotation.from_euler("zyx", [0.3, -0.2, 0.5]).as_matrix()
    RF = Rotation.from_euler("zyx", [-1.0, 0.4, 1.2]).as_matrix()
    ts = np.linspace(0.5, 2.5, 11)
    R, w, a = armlab.rottraj(R0, RF, [0.5, 2.5], ts)
    check_out(R, shape=(11, 3, 3))
    check_out(w, a, shape=(3, 11))
    slerp = Slerp([0.5, 2.5], Rotation.from_matrix([R0, RF]))
    np.testing.assert_allclose(R, slerp(ts).as_matrix(), atol=1e-12)
    # omega = R0 phi / (tf - t0), phi the rotation vector of R0^T RF; alpha = 0.
    phi = Rotation.from_matrix(R0.T @ RF).as_rotvec()
    np.testing.assert_allclose(w, np.tile((R0 @ phi / 2.0)[:, None], 11), atol=1e-12)
    np.testing.assert_allclose(a, 0, atol=0)
    # A given time scaling [s; sd; sdd].
    s = np.stack([ts / 4, np.full(11, 0.25), np.zeros(11)])
    R2, w2, _ = armlab.rottraj(R0, RF, [0.5, 2.5], ts, time_scaling=s)
    np.testing.assert_allclose(R2[4], slerp(0.5 + 2.0 * ts[4] / 4).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(w2[:, 0], R0 @ phi * 0.25, atol=1e-12)


def test_transformtraj_line_and_slerp():
    T0 = armlab.eul2tform([0.1, 0.2, 0.3]) @ armlab.trvec2tform([0.0, 0.0, 0.0])
    TF = armlab.trvec2tform([1.0, 2.0, -1.0]) @ armlab.eul2tform([1.0, -0.5, 0.2])
    ts = np.linspace(0, 2, 9)
    tf, vel, acc = armlab.transformtraj(T0, TF, [0, 2], ts)
    check_out(tf, shape=(9, 4, 4))
    check_out(vel, acc, shape=(6, 9))
    for k, t in enumerate(ts):
        np.testing.assert_allclose(tf[k, :3, 3], T0[:3, 3] + t / 2 * (TF[:3, 3] - T0[:3, 3]), atol=1e-14)
    np.testing.assert_allclose(vel[3:, 0], (TF[:3, 3] - T0[:3, 3]) / 2, atol=1e-15)
    R, w, _ = armlab.rottraj(T0[:3, :3].copy(), TF[:3, :3].copy(), [0, 2], ts)
    np.testing.assert_allclose(tf[:, :3, :3], R, atol=1e-15)
    np.testing.assert_allclose(vel[:3], w, atol=1e-15)


@pytest.mark.parametrize("call, message", [
    (lambda: armlab.cubicpolytraj(W.astype(np.float32), TP, TS), "waypoints: expected dtype float64"),
    (lambda: armlab.cubicpolytraj(W[0], TP, TS), r"waypoints: expected shape \(n, p\), got \(4,\)"),
    (lambda: armlab.cubicpolytraj(W, TP[::-1].copy(), TS), "timePoints"),
    (lambda: armlab.cubicpolytraj(W, TP, TS, velocity_boundary_condition=np.zeros((2, 3))),
     r"velocity_boundary_condition: expected shape \(2, 4\)"),
    (lambda: armlab.cubicpolytraj(np.asfortranarray(W), TP, TS), "not C-contiguous"),
    (lambda: armlab.trapveltraj(W, 10**7), "at most"),
    (lambda: armlab.bsplinepolytraj(W[:, :3].copy(), [0, 1], TS), "at least 4 are needed"),
    (lambda: armlab.rottraj(2 * np.eye(3), np.eye(3), [0, 1], TS), "R0"),
    (lambda: armlab.transformtraj(np.eye(4), np.eye(4), [1, 0], TS), r"tInterval: time 2 \(0\) is not after time 1"),
    (lambda: armlab.rottraj(np.eye(3), np.eye(3), [0, 1], TS, time_scaling=np.zeros((3, 2))),
     r"time_scaling: expected shape \(3, 101\)"),
])
def test_bad_trajectory_input_is_a_value_error(call, message):
    with pytest.raises(ValueError, match=message) as e:
        call()
    assert isinstance(e.value, armlab.InputError)
