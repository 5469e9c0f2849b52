"""Every error class: bad input is a ValueError (armlab.InputError), the rest armlab.Error
subclasses; messages are the library's one line; shapes and dtypes are refused, not
reinterpreted."""

import numpy as np
import pytest

import armlab


def test_class_hierarchy():
    assert issubclass(armlab.InputError, ValueError)
    assert issubclass(armlab.InputError, armlab.Error)
    assert issubclass(armlab.UrdfError, armlab.InputError)
    assert issubclass(armlab.NoClosedFormError, armlab.Error)
    assert not issubclass(armlab.NoClosedFormError, ValueError)
    assert issubclass(armlab.OutputError, armlab.Error)


def test_wrong_length_names_the_expected_shape(mover6):
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\), got \(5,\)"):
        mover6.get_transform(np.zeros(5), "link6")
    with pytest.raises(armlab.InputError, match=r"expected shape \(N, 6\), got \(6,\)"):
        mover6.fk_many(np.zeros(6), "link6")
    with pytest.raises(armlab.InputError, match=r"T: expected shape \(4, 4\), got \(3, 4\)"):
        mover6.inverse_kinematics("link6", np.zeros((3, 4)))


def test_dtype_and_layout_are_refused_not_converted(mover6):
    with pytest.raises(armlab.InputError, match=r"q: expected dtype float64, got int64 \(convert explicitly, e.g. q.astype\(numpy.float64\)\)"):
        mover6.get_transform(np.zeros(6, dtype=np.int64), "link6")
    with pytest.raises(armlab.InputError, match="expected dtype float64, got float32"):
        mover6.get_transform(np.zeros(6, dtype=np.float32), "link6")
    with pytest.raises(armlab.InputError, match="not C-contiguous"):
        mover6.fk_many(np.zeros((6, 8)).T[:, :6], "link6")  # a transposed (8, 6) view
    with pytest.raises(armlab.InputError, match="expected a float64 numpy array or a list"):
        mover6.get_transform("0,0,0,0,0,0", "link6")
    # A list of numbers is fine.
    assert mover6.get_transform([0.0] * 6, "link6").shape == (4, 4)


def test_library_messages(mover6):
    with pytest.raises(armlab.InputError, match="no body or frame named 'nope'"):
        mover6.get_transform(mover6.home_configuration(), "nope")
    with pytest.raises(armlab.InputError, match="joint 'joint2' has the non-finite value NaN"):
        mover6.get_transform([0, np.nan, 0, 0, 0, 0], "link6")
    with pytest.raises(armlab.InputError, match=r"Q\[3\]: joint 'joint1' has the non-finite value inf"):
        Q = np.zeros((5, 6))
        Q[3, 0] = np.inf
        mover6.fk_many(Q, "link6")
    with pytest.raises(armlab.InputError, match="IK target: not a rigid transform"):
        mover6.inverse_kinematics("link6", 2 * np.eye(4))
    with pytest.raises(armlab.InputError, match="IK weight #0 is -1"):
        mover6.inverse_kinematics("link6", np.eye(4), weights=[-1, 1, 1, 1, 1, 1])
    with pytest.raises(armlab.InputError, match="IK weights are all zero"):
        mover6.inverse_kinematics("link6", np.eye(4), weights=np.zeros(6))
    with pytest.raises(armlab.InputError, match="unknown solver 'newton'"):
        mover6.inverse_kinematics("link6", np.eye(4), solver="newton")
    with pytest.raises(armlab.InputError, match="'base_link' is the base of the tree"):
        mover6.inverse_kinematics("base_link", np.eye(4))
    robot = armlab.load("lab-task1")
    with pytest.raises(armlab.InputError, match="body 'x' has no moving joint between it and the base 'base'"):
        tree = robot.tree
        tree.add_body(armlab.RigidBody("x"), "base")
        tree.compile().ik_many("x", np.eye(4)[None])
    with pytest.raises(armlab.InputError, match=r"unknown robot 'ur99'"):
        armlab.load("ur99")


def test_tree_rules():
    tree = armlab.RigidBodyTree("base")
    tree.add_body(armlab.RigidBody("b1"), "base")
    with pytest.raises(armlab.InputError, match="a body named 'b1' is already in the tree"):
        tree.add_body(armlab.RigidBody("b1"), "base")
    j = armlab.Joint("j", "revolute")
    with pytest.raises(armlab.InputError, match="home position 4 is outside the limits"):
        j.home_position = 4.0
    with pytest.raises(armlab.InputError, match="not a non-zero finite vector"):
        j.axis = [0, 0, 0]
    with pytest.raises(armlab.InputError, match="unknown joint type 'ball'"):
        armlab.Joint("k", "ball")
    with pytest.raises(armlab.InputError, match="a body name must not be empty"):
        armlab.RigidBody("")


def test_no_closed_form_error():
    robot = armlab.load("lab-task1")
    with pytest.raises(armlab.NoClosedFormError, match="no closed-form IK for body 'endeffector'"):
        robot.inverse_kinematics("endeffector", np.eye(4), solver="analytic")
    with pytest.raises(armlab.NoClosedFormError):
        robot.inverse_kinematics_all("endeffector", np.eye(4))


def test_urdf_error_names_file_line_column(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text('<robot name="r">\n  <link/>\n</robot>\n')
    with pytest.raises(armlab.UrdfError, match=r"bad.urdf:2:3: <link>: missing required attribute 'name'"):
        armlab.load(str(p))
    with pytest.raises(armlab.UrdfError, match="cannot read the file"):
        armlab.load(str(tmp_path / "missing.urdf"))


def test_output_error(tmp_path, mover6):
    with pytest.raises(armlab.OutputError, match="cannot write"):
        mover6.show(tmp_path / "no" / "such" / "dir" / "x.svg")
    with pytest.raises(armlab.InputError, match="must end in .svg or .png"):
        mover6.show(tmp_path / "x.jpg")
    with pytest.raises(armlab.InputError, match="unknown view 'top'"):
        mover6.show(tmp_path / "x.svg", view="top")


def test_the_stubs_name_every_public_function_class_and_method():
    # armlab.pyi is written by hand: every public name of the module (and every Robot method)
    # must appear in it, and it must name nothing the module lacks.
    import ast
    import os
    stub = os.path.join(os.path.dirname(__file__), "..", "armlab.pyi")
    tree = ast.parse(open(stub).read())
    def typed_dict(n):
        return isinstance(n, ast.ClassDef) and any(getattr(b, "id", "") == "TypedDict" for b in n.bases)
    top = {n.name for n in tree.body
           if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and not typed_dict(n)}
    public = {k for k in dir(armlab) if not k.startswith("_") and callable(getattr(armlab, k))}
    assert public == top
    robot_stub = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Robot")
    methods = {n.name for n in robot_stub.body if isinstance(n, ast.FunctionDef)}
    assert {k for k in dir(armlab.Robot) if not k.startswith("_")} == methods


def test_help_is_useful():
    # help(armlab.load) shows the signature, what it accepts and what it raises; every public
    # function, class and Robot method has a docstring.
    import pydoc
    text = pydoc.render_doc(armlab.load, renderer=pydoc.plaintext)
    assert "load(name_or_path, srdf=None, *, packages=None" in text
    assert "mover6" in text and "xacro" in text and "UrdfError" in text
    for name in dir(armlab):
        obj = getattr(armlab, name)
        if not name.startswith("_") and callable(obj):
            assert obj.__doc__ and len(obj.__doc__) > 20, name
    for name in dir(armlab.Robot):
        if not name.startswith("_"):
            assert getattr(armlab.Robot, name).__doc__, name
    assert "**options" in armlab.Robot.inverse_kinematics.__text_signature__
    assert "max_iterations" in armlab.Robot.inverse_kinematics.__doc__


def test_float_seconds_and_counts_are_checked_not_panicked(mover6):
    """Issue 30: every float-seconds keyword goes through one checked conversion (no
    PanicException), and `max_iterations` honours the range its message states."""
    T = mover6.get_transform(mover6.home_configuration(), "link6")
    for bad in [1.9e19, 1e308, float("inf"), float("nan"), -1.0, 0.0, 86400.5]:
        with pytest.raises(armlab.InputError, match=r"max_time: expected seconds in \(0, 86400\]"):
            mover6.inverse_kinematics("link6", T, max_time=bad)
        with pytest.raises(armlab.InputError, match="max_time"):
            mover6.ik_many("link6", T[None], max_time=bad)
        with pytest.raises(armlab.InputError, match="max_time"):
            mover6.generalized_inverse_kinematics(
                [{"type": "pose_target", "end_effector": "link6"}], max_time=bad
            )
    for bad in [0, 15_000_001]:
        with pytest.raises(armlab.InputError, match=r"max_iterations: expected an int in 1\.\.="):
            mover6.inverse_kinematics("link6", T, max_iterations=bad)
    assert mover6.inverse_kinematics("link6", T, max_time=86400.0, max_iterations=1)[1]


def test_threads_keep_one_pool_not_one_per_count(mover6):
    """`threads=1..40` in turn once left 820 threads alive: the pool of the last count is kept
    and every other one is freed."""
    import os
    import time

    def alive():
        return len(os.listdir("/proc/self/task"))

    qs = np.zeros((4, 6))
    before = alive()
    for k in range(1, 41):
        mover6.fk_many(qs, "link6", threads=k)
    # Freed pools' threads end shortly after; allow for the kept pool's 40 and some slack.
    deadline = time.time() + 10
    while alive() > before + 40 + 8 and time.time() < deadline:
        time.sleep(0.1)
    assert alive() <= before + 40 + 8, (before, alive())


def test_transform_helpers_refuse_non_finite_input():
    for f, n in [(armlab.eul2tform, 3), (armlab.trvec2tform, 3), (armlab.axang2tform, 4)]:
        for bad in [float("nan"), float("inf")]:
            v = [0.0] * n
            v[0] = bad
            if f is armlab.axang2tform:
                v[2] = 1.0
            with pytest.raises(armlab.InputError, match="not a finite number|finite"):
                f(v)


def test_constraint_attributes_are_checked_when_set():
    c = armlab.ConstraintAiming("link6")
    for name, bad in [
        ("target_point", "abc"),
        ("target_point", [1, 2]),
        ("angular_tolerance", "x"),
        ("end_effector", 3),
        ("weights", [1, 2]),
    ]:
        with pytest.raises(armlab.InputError, match=f"aiming, {name}"):
            setattr(c, name, bad)
    c.target_point = [1.0, 2.0, 3.0]
    assert list(c.target_point) == [1.0, 2.0, 3.0]
    with pytest.raises(armlab.InputError, match="pose_target, target_transform"):
        armlab.ConstraintPoseTarget("link6", target_transform=np.zeros((4, 4)))
    with pytest.raises(armlab.InputError, match="cartesian_bounds, bounds"):
        armlab.ConstraintCartesianBounds("link6", bounds=[[0, 1], [0, 1]])
    b = armlab.ConstraintJointBounds(np.zeros((6, 2)))
    with pytest.raises(armlab.InputError, match="joint_bounds, bounds"):
        b.bounds = np.zeros((6, 3))
