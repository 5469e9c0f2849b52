"""Robot's dynamics against Pinocchio (PyPI `pin`) on example-robot-data arms, and by identity.

Both libraries import the same URDF. Conventions bridged (Pinocchio's documentation):
crba fills the upper triangle only; pin.Force is (linear, angular) and acts on a joint in its
LOCAL frame, so a base-frame wrench about the base origin is oMi.actInv of it; a continuous
joint has nq = 2 (cos, sin); a mimic joint (Panda's second finger) is an ordinary joint in
Pinocchio, folded here with G (qd_pin = G qd, tau = G^T tau_pin, M = G^T M_pin G).
"""

import numpy as np
import pinocchio as pin
import pytest

import armlab

from test_pinocchio import mimics, pin_q

TOL = 1e-9
G = [0.3, -0.2, -9.81]


def rel(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(np.max(np.abs(b)), 1e-3)


@pytest.fixture
def arm(arm_urdf):
    path, _ = arm_urdf
    tree = armlab.import_urdf(path)
    tree.gravity = G
    robot = tree.compile()
    model = pin.buildModelFromUrdf(path)
    model.gravity.linear = np.array(G)
    mim = mimics(path)
    names = robot.joint_names
    Gm = np.zeros((model.nv, len(names)))
    for j in range(1, model.njoints):
        name, iv = model.names[j], model.joints[j].idx_v
        if name in mim:
            Gm[iv, names.index(mim[name][0])] = mim[name][1]
        else:
            Gm[iv, names.index(name)] = 1.0

    def to_pin(q):
        values = dict(zip(names, q))
        for m, (target, mult, off) in mim.items():
            values[m] = mult * values[target] + off
        return pin_q(model, values)

    return robot, model, model.createData(), Gm, to_pin, bool(mim)


def test_gravity_is_the_trees_and_read_only():
    tree = armlab.RigidBodyTree("base")
    assert np.array_equal(tree.compile().gravity, [0, 0, 0])
    tree.gravity = [0, 0, -9.81]
    robot = tree.compile()
    assert robot.gravity.shape == (3,) and robot.gravity.dtype == np.float64
    assert np.array_equal(robot.gravity, [0, 0, -9.81])
    with pytest.raises(AttributeError):
        robot.gravity = [0, 0, 0]


def test_dynamics_agree_with_pinocchio(arm):
    robot, model, data, Gm, to_pin, has_mimic = arm
    rng = np.random.default_rng(3)
    n = robot.num_joints
    for seed in range(5):
        q = robot.random_configuration(seed=seed)
        qd, qdd, tau = rng.uniform(-2, 2, n), rng.uniform(-3, 3, n), rng.uniform(-20, 20, n)
        qp, vp, ap = to_pin(q), Gm @ qd, Gm @ qdd
        body = robot.body_names[-2]
        wrench = rng.uniform(-5, 5, 6)
        fext = robot.external_force(body, wrench)
        assert fext.shape == (len(robot.body_names), 6)
        pin.forwardKinematics(model, data, qp)
        fp = [pin.Force.Zero() for _ in range(model.njoints)]
        j = model.frames[model.getFrameId(body, pin.FrameType.BODY)].parentJoint
        fp[j] = data.oMi[j].actInv(pin.Force(wrench[3:], wrench[:3]))
        tau_id = robot.inverse_dynamics(q, qd, qdd, fext)
        assert tau_id.shape == (n,) and tau_id.dtype == np.float64
        assert rel(tau_id, Gm.T @ pin.rnea(model, data, qp, vp, ap, fp)) < TOL
        M = pin.crba(model, data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        Mr = Gm.T @ M @ Gm
        assert rel(robot.mass_matrix(q), Mr) < TOL
        assert rel(robot.gravity_torque(q), Gm.T @ pin.computeGeneralizedGravity(model, data, qp)) < TOL
        g = model.gravity.linear.copy()
        model.gravity.linear = np.zeros(3)
        c = Gm.T @ pin.rnea(model, data, qp, vp, np.zeros(model.nv))
        model.gravity.linear = g
        assert rel(robot.velocity_product(q, qd), c) < TOL
        if has_mimic:
            nle = pin.rnea(model, data, qp, vp, np.zeros(model.nv), fp)
            want = np.linalg.solve(Mr, tau - Gm.T @ nle)
        else:
            want = pin.aba(model, data, qp, vp, tau, fp)
        assert rel(robot.forward_dynamics(q, qd, tau, fext), want) < TOL


def test_center_of_mass_counts_every_body(arm):
    robot, model, data, Gm, to_pin, _ = arm
    q = robot.random_configuration(seed=4)
    com, J = robot.center_of_mass(q)
    assert com.shape == (3,) and J.shape == (3, robot.num_joints)
    # By hand from the description: every body's mass at its world centre of mass.
    tree = robot.tree
    h, m = np.zeros(3), 0.0
    for name in robot.body_names:
        b = tree.get_body(name)
        T = robot.get_transform(q, name)
        h += b.mass * (T[:3, :3] @ np.asarray(b.center_of_mass) + T[:3, 3])
        m += b.mass
    assert np.allclose(com, h / m, atol=1e-12)
    # The Jacobian: Pinocchio's over the moving subtrees, scaled by their share of the mass.
    qp = to_pin(q)
    pin.centerOfMass(model, data, qp)
    Jp = pin.jacobianCenterOfMass(model, data, qp)
    assert rel(J, data.mass[0] / m * Jp @ Gm) < TOL


def test_batch_rows_must_match():
    robot = armlab.load("mover6")
    Q = np.stack([robot.random_configuration(seed=s) for s in range(20)])
    with pytest.raises(armlab.InputError):
        robot.inverse_dynamics_many(Q, Q, Q[:3])


def test_batches_on_a_massive_arm(arm):
    robot = arm[0]
    rng = np.random.default_rng(5)
    n = robot.num_joints
    Q = np.stack([robot.random_configuration(seed=s) for s in range(50)])
    QD, QDD = rng.uniform(-1, 1, (50, n)), rng.uniform(-1, 1, (50, n))
    TAU = robot.inverse_dynamics_many(Q, QD, QDD, threads=2)
    assert TAU.shape == (50, n)
    for i in (0, 17, 49):
        assert np.array_equal(TAU[i], robot.inverse_dynamics(Q[i], QD[i], QDD[i]))
    back = robot.forward_dynamics_many(Q, QD, TAU)
    assert np.max(np.abs(back - QDD)) < 1e-8


def test_a_robot_without_mass_is_zero_and_forward_dynamics_refuses():
    robot = armlab.load("mover6")
    q = robot.random_configuration(seed=1)
    assert np.all(robot.inverse_dynamics(q, np.ones(6), np.ones(6)) == 0)
    assert np.all(robot.mass_matrix(q) == 0)
    with pytest.raises(ValueError, match="link1.*link6"):
        robot.forward_dynamics(q, None, np.zeros(6))
    with pytest.raises(armlab.InputError, match=r"qd: expected shape \(6,\)"):
        robot.inverse_dynamics(q, np.zeros(5))
    with pytest.raises(armlab.InputError, match="non-finite"):
        robot.inverse_dynamics(q, np.full(6, np.nan))
    with pytest.raises(armlab.InputError, match="fext"):
        robot.inverse_dynamics(q, fext=np.zeros((2, 6)))
    with pytest.raises(armlab.InputError):
        robot.external_force("base_link", np.zeros(6))


def test_torques_along_a_trajectory_and_effort_limits(arm):
    robot = arm[0]
    n = robot.num_joints
    W = np.ascontiguousarray(np.stack([robot.random_configuration(seed=1), robot.random_configuration(seed=2)]).T)
    q, qd, qdd, t = armlab.trapveltraj(W, 51, end_time=0.5)
    c = np.ascontiguousarray
    tau = robot.inverse_dynamics_many(c(q.T), c(qd.T), c(qdd.T)).T
    assert tau.shape == (n, 51)
    for k in (0, 25, 50):
        assert np.array_equal(tau[:, k], robot.inverse_dynamics(c(q[:, k]), c(qd[:, k]), c(qdd[:, k])))
    limits = robot.effort_limits
    assert limits.shape == (n,) and np.all(limits > 0)
    over = np.abs(tau) > limits[:, None]
    assert over.shape == (n, 51)
