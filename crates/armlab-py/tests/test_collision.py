"""Collision checking from Python: hand-placed cases whose distances are derived by hand, the
MATLAB layout of check_collision, SRDF pairs, load_scene, bad input, and the Panda against coal.

The robot of the hand cases: base (no geometry) -> prismatic x -> l1 -> prismatic z (at +1 z) ->
l2 -> prismatic z (at +1 z) -> l3, each body a sphere of radius 0.1 at its origin, so at
q = (a, b, c) the centres are l1 (a, 0, 0), l2 (a, 0, 1 + b), l3 (a, 0, 2 + b + c). l1-l2 and
l2-l3 are parent-child (skipped, as MATLAB's SkippedSelfCollisions "parent"); l1-l3 is checked.
"""

import math
import os

import numpy as np
import pytest

import armlab

R = 0.1

URDF = """<robot name="beads">
  <link name="base"/>
  {links}
  <joint name="j1" type="prismatic"><parent link="base"/><child link="l1"/>
    <axis xyz="1 0 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0 0 1"/>
    <axis xyz="0 0 1"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0 0 1"/>
    <axis xyz="0 0 1"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
</robot>
"""
LINK = ('<link name="{n}"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'
        '</inertial><collision><geometry><sphere radius="{r}"/></geometry></collision></link>')


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


@pytest.fixture
def beads_path(tmp_path):
    links = "\n".join(LINK.format(n=n, r=R) for n in ("l1", "l2", "l3"))
    return write(tmp_path, "beads.urdf", URDF.format(links=links))


@pytest.fixture
def beads(beads_path):
    return armlab.load(beads_path)


def at(x, y, z):
    return armlab.trvec2tform([x, y, z])


def placed(obj, T):
    obj.pose = T
    return obj


def test_names_and_poses():
    b = armlab.CollisionBox(0.2, 0.4, 0.6)
    assert (b.x, b.y, b.z) == (0.2, 0.4, 0.6)
    np.testing.assert_array_equal(b.pose, np.eye(4))
    T = armlab.eul2tform([0.3, 0.2, 0.1]) @ at(1, 2, 3)
    b.pose = T
    np.testing.assert_allclose(b.pose, T, atol=1e-15)
    assert armlab.CollisionSphere(0.5).radius == 0.5
    c = armlab.CollisionCylinder(0.1, 2.0)
    assert (c.radius, c.length) == (0.1, 2.0)
    k = armlab.CollisionCapsule(0.1, 0.0)
    assert (k.radius, k.length) == (0.1, 0.0)
    m = armlab.CollisionMesh(np.eye(4, 3))
    assert m.vertices.shape == (4, 3)


def test_two_spheres_and_the_matlab_layout(beads):
    assert beads.body_names == ["l1", "l2", "l3"]
    ball = placed(armlab.CollisionSphere(0.2), at(1, 0, 0))
    (self_hit, world_hit), sep, wit = beads.check_collision([0, 0, 0], [ball])
    assert (self_hit, world_hit) == (False, False)
    n = 3 + 1 + 1  # bodies, one world object, the base last
    assert sep.shape == (n, n) and wit.shape == (3 * n, 2 * n)
    np.testing.assert_array_equal(sep, sep.T)
    # Centre distances minus both radii.
    assert sep[0, 3] == pytest.approx(1 - 0.3, abs=1e-9)
    assert sep[1, 3] == pytest.approx(math.sqrt(2) - 0.3, abs=1e-9)
    assert sep[2, 3] == pytest.approx(math.sqrt(5) - 0.3, abs=1e-9)
    assert sep[0, 2] == pytest.approx(2 - 0.2, abs=1e-9)
    # Skipped: parent-child pairs, the diagonal, the base (no geometry).
    for i, j in [(0, 1), (1, 2), (0, 0), (3, 3), (4, 0), (4, 3)]:
        assert sep[i, j] == np.inf
    # Witness block (l1, world 0): the point on l1 then the point on the ball.
    blk = wit[0:3, 2 * 3:2 * 3 + 2]
    np.testing.assert_allclose(blk[:, 0], [0.1, 0, 0], atol=1e-9)
    np.testing.assert_allclose(blk[:, 1], [0.8, 0, 0], atol=1e-9)
    # The transposed block swaps the columns.
    np.testing.assert_allclose(wit[3 * 3:3 * 3 + 3, 0:2], blk[:, ::-1], atol=1e-12)
    # Self block (l1, l3): l1's top and l3's bottom.
    np.testing.assert_allclose(wit[0:3, 4:6], [[0, 0], [0, 0], [0.1, 1.9]], atol=1e-9)


def test_box_cylinder_capsule_mesh_by_hand(beads):
    q = [0, 0, 0]
    # Box 0.2 x 0.4 x 0.6 at (0, 2, 0): nearest face y = 1.8, so l1 is 1.8 - 0.1 away; l2 at
    # (0, 0, 1) meets the edge (y 1.8, z 0.3).
    box = placed(armlab.CollisionBox(0.2, 0.4, 0.6), at(0, 2, 0))
    _, sep, _ = beads.check_collision(q, [box], exhaustive=True)
    assert sep[0, 3] == pytest.approx(1.7, abs=1e-9)
    assert sep[1, 3] == pytest.approx(math.hypot(1.8, 0.7) - 0.1, abs=1e-9)
    # Turned 90 degrees about z the box is 0.2 deep along y: nearest face y = 1.9.
    box.pose = at(0, 2, 0) @ armlab.axang2tform([0, 0, 1, math.pi / 2])
    _, sep, _ = beads.check_collision(q, [box])
    assert sep[0, 3] == pytest.approx(1.8, abs=1e-9)
    # Cylinder r 0.1, length 1 along z at (0.5, 0, 0): its side is 0.4 from l1's centre.
    cyl = placed(armlab.CollisionCylinder(0.1, 1.0), at(0.5, 0, 0))
    # Capsule r 0.1, segment 1 along z at (0, 0, -2): its top is at z = -1.5 + 0.1.
    cap = placed(armlab.CollisionCapsule(0.1, 1.0), at(0, 0, -2))
    # Cylinder turned about y (axis along x) at (0, 0, -1): its top is at z = -0.9.
    lying = placed(armlab.CollisionCylinder(0.1, 1.0), at(0, 0, -1) @ armlab.axang2tform([0, 1, 0, math.pi / 2]))
    # Mesh: the cube [2, 3]^3, nearest corner (2, 2, 2).
    cube = armlab.CollisionMesh([[x, y, z] for x in (2, 3) for y in (2, 3) for z in (2, 3)])
    _, sep, _ = beads.check_collision(q, [cyl, cap, lying, cube], exhaustive=True)
    assert sep.shape == (8, 8)
    assert sep[0, 3] == pytest.approx(0.5 - 0.1 - 0.1, abs=1e-9)
    assert sep[0, 4] == pytest.approx(1.4 - 0.1, abs=1e-9)
    assert sep[0, 5] == pytest.approx(0.9 - 0.1, abs=1e-9)
    assert sep[0, 6] == pytest.approx(math.sqrt(12) - 0.1, abs=1e-7)
    for i in range(3, 7):  # world-world pairs are never checked
        for j in range(3, 7):
            assert sep[i, j] == np.inf


def test_colliding_nan_and_first_collision(beads):
    ball = placed(armlab.CollisionSphere(0.2), at(1, 0, 0))
    # l1 at x = 0.75: centres 0.25 apart, radii 0.3: overlapping.
    (s, w), sep, wit = beads.check_collision([0.75, 0, 0], [ball])
    assert (s, w) == (False, True)
    assert np.isnan(sep[0, 3]) and np.isnan(sep[3, 0])
    assert np.isnan(wit[0:3, 6:8]).all()
    # Not exhaustive: the check stopped there, later world pairs stay unchecked (inf).
    assert sep[1, 3] == np.inf and sep[2, 3] == np.inf
    (s, w), sep, _ = beads.check_collision([0.75, 0, 0], [ball], exhaustive=True)
    assert sep[1, 3] == pytest.approx(math.hypot(0.25, 1) - 0.3, abs=1e-9)
    # Self: l3 brought down to z = 0.1 meets l1 (centres 0.1 apart, radii 0.2).
    (s, w), sep, _ = beads.check_collision([0, 0, -1.9])
    assert (s, w) == (True, False)
    assert np.isnan(sep[0, 2])
    (s, w), sep, _ = beads.check_collision([0, 0, -1.9], ignore_self=True)
    assert (s, w) == (False, False)
    assert np.isinf(sep[:3, :3]).all()


def test_distances(beads):
    ball = placed(armlab.CollisionSphere(0.2), at(1, 0, 0))
    d = beads.distances([0.75, 0, 0], (ball,))
    got = {(p["a"], p["b"]): p for p in d}
    assert set(got) == {("l1", "l3"), ("l1", "world:0"), ("l2", "world:0"), ("l3", "world:0")}
    assert got[("l1", "l3")]["distance"] == pytest.approx(1.8, abs=1e-9)
    # Overlapping: minus the penetration depth, 0.3 - 0.25.
    assert got[("l1", "world:0")]["distance"] == pytest.approx(-0.05, abs=1e-9)
    p = got[("l3", "world:0")]
    c3, cb = np.array([0.75, 0, 2]), np.array([1, 0, 0])
    u = (cb - c3) / np.linalg.norm(cb - c3)
    assert p["distance"] == pytest.approx(np.linalg.norm(cb - c3) - 0.3, abs=1e-9)
    np.testing.assert_allclose(p["point_a"], c3 + 0.1 * u, atol=1e-7)
    np.testing.assert_allclose(p["point_b"], cb - 0.2 * u, atol=1e-7)


SRDF = """<robot name="beads">
  <disable_collisions link1="l1" link2="l3" reason="Never"/>
</robot>
"""


def test_srdf_pair_skipped(tmp_path, beads_path):
    srdf = write(tmp_path, "beads.srdf", SRDF)
    r = armlab.load(beads_path, srdf)
    (s, _), sep, _ = r.check_collision([0, 0, -1.9])  # l1 and l3 overlap, but are disabled
    assert not s and sep[0, 2] == np.inf
    assert ("l1", "l3") not in {(p["a"], p["b"]) for p in r.distances([0, 0, 0])}
    r2 = armlab.load(beads_path, srdf=srdf)
    assert r2.check_collision([0, 0, -1.9])[1][0, 2] == np.inf
    bad = write(tmp_path, "bad.srdf", SRDF.replace('link2="l3"', 'link2="nope"'))
    with pytest.raises(armlab.InputError, match="nope"):
        armlab.load(beads_path, srdf=bad)


SCENE = """world:
  collision_objects:
    - id: table
      header: {frame_id: base}
      pose: {position: {x: 1, y: 0, z: 0}, orientation: {x: 0, y: 0, z: 0, w: 1}}
      primitives:
        - {type: 1, dimensions: [0.2, 0.4, 0.6]}
        - {type: sphere, dimensions: [0.2]}
      primitive_poses:
        - {position: {x: 0, y: 0, z: 0}, orientation: {w: 1}}
        - {position: {x: 0, y: 0, z: 1}, orientation: {x: 0, y: 0, z: 0.7071067811865476, w: 0.7071067811865476}}
    - id: post
      primitives: [{type: 3, dimensions: [0.5, 0.05]}]
      primitive_poses: [{position: {x: 0, y: -1, z: 0}}]
    - id: wedge
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}, {x: 1, y: 0, z: 0}, {x: 0, y: 1, z: 0}, {x: 0, y: 0, z: 1}]
          triangles: [{vertex_indices: [0, 1, 2]}, {vertex_indices: [0, 1, 3]}, {vertex_indices: [0, 2, 3]}, {vertex_indices: [1, 2, 3]}]
      pose: {position: {x: 0, y: 0, z: 5}}
"""


def test_load_scene(tmp_path, beads):
    objs = armlab.load_scene(write(tmp_path, "scene.yaml", SCENE))
    assert [type(o).__name__ for o in objs] == ["CollisionBox", "CollisionSphere", "CollisionCylinder", "CollisionMesh"]
    box, ball, post, wedge = objs
    assert (box.x, box.y, box.z) == (0.2, 0.4, 0.6)
    np.testing.assert_allclose(box.pose, at(1, 0, 0), atol=1e-12)
    assert ball.radius == 0.2
    # The object's pose then the primitive's: (1, 0, 1), turned 90 degrees about z.
    np.testing.assert_allclose(ball.pose, at(1, 0, 1) @ armlab.axang2tform([0, 0, 1, math.pi / 2]), atol=1e-12)
    # MoveIt's cylinder is [height, radius].
    assert (post.radius, post.length) == (0.05, 0.5)
    np.testing.assert_allclose(post.pose, at(0, -1, 0), atol=1e-12)
    np.testing.assert_allclose(wedge.pose, at(0, 0, 5), atol=1e-12)
    # The scene as a world: l1 at the origin is 0.9 - 0.1 from the box, 0.95 - 0.1 from the post.
    _, sep, _ = beads.check_collision([0, 0, 0], objs, exhaustive=True)
    assert sep.shape == (8, 8)
    assert sep[0, 3] == pytest.approx(0.8, abs=1e-9)
    assert sep[0, 5] == pytest.approx(0.85, abs=1e-9)
    # l3 at (0, 0, 2) is 3 below the wedge's corner at z = 5: 3 - 0.1.
    assert sep[2, 6] == pytest.approx(2.9, abs=1e-7)
    bad = write(tmp_path, "other.yaml", SCENE.replace("{type: 3, dimensions: [0.5, 0.05]}", "{type: 3, dimensions: [0.5]}"))
    with pytest.raises(armlab.InputError, match="dimensions"):
        armlab.load_scene(bad)


def test_bad_input(beads):
    for make in (lambda: armlab.CollisionBox(-1, 1, 1), lambda: armlab.CollisionSphere(0),
                 lambda: armlab.CollisionSphere(float("nan")), lambda: armlab.CollisionCylinder(0.1, -1),
                 lambda: armlab.CollisionCapsule(-0.1, 1), lambda: armlab.CollisionMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]]),
                 lambda: armlab.CollisionMesh(np.zeros((5, 2)))):
        with pytest.raises(armlab.InputError):
            make()
    s = armlab.CollisionSphere(0.1)
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(armlab.InputError):
        s.pose = T
    with pytest.raises(armlab.InputError):
        s.pose = 2 * np.eye(4)
    with pytest.raises(armlab.InputError):
        s.pose = np.eye(3)
    np.testing.assert_array_equal(s.pose, np.eye(4))  # unchanged by the refused sets
    with pytest.raises(armlab.InputError):
        beads.check_collision([0, 0])
    with pytest.raises(armlab.InputError):
        beads.check_collision([0, 0, np.nan])
    with pytest.raises(armlab.InputError):
        beads.distances([0, 0, 0, 0])
    with pytest.raises(armlab.InputError, match=r"world\[1\]"):
        beads.check_collision([0, 0, 0], [s, "box"])
    assert issubclass(armlab.InputError, ValueError)


def test_panda_agrees_with_coal():
    """The Panda with its SRDF among random boxes, spheres, cylinders and capsules: every pair's
    distance agrees with coal (meshes as convex hulls on both sides, as in armlab-collision's
    Rust comparison) to 1e-5 m, and the booleans agree away from contact."""
    coal = pytest.importorskip("coal")
    pin = pytest.importorskip("pinocchio")
    from conftest import erd_share

    share = erd_share()
    os.environ["ROS_PACKAGE_PATH"] = os.path.dirname(share)
    urdf = os.path.join(share, "robots", "panda_description", "urdf", "panda.urdf")
    srdf = os.path.join(share, "robots", "panda_description", "srdf", "panda.srdf")
    robot = armlab.load(urdf, srdf)
    model = pin.buildModelFromUrdf(urdf)
    gmodel = pin.buildGeomFromUrdf(model, urdf, pin.COLLISION, package_dirs=[os.path.dirname(share)])
    data, gdata = model.createData(), pin.GeometryData(gmodel)
    geoms = {}
    for i, go in enumerate(gmodel.geometryObjects):
        g = go.geometry
        if isinstance(g, coal.BVHModelBase):
            g.buildConvexRepresentation(False)
            g = g.convex
        geoms.setdefault(model.frames[go.parentFrame].name, []).append((i, g))
    from test_pinocchio import mimics

    mimic = mimics(urdf)
    rng = np.random.default_rng(7)
    req = coal.DistanceRequest()
    req.gjk_tolerance = 1e-10
    names = robot.body_names
    checked = 0
    for _ in range(4):
        q = rng.uniform(robot.lower_limits, robot.upper_limits)
        world, cworld = [], []
        for k in range(8):
            T = armlab.eul2tform(rng.uniform(-math.pi, math.pi, 3))
            T[:3, 3] = rng.uniform([-0.8, -0.8, 0.0], [0.8, 0.8, 1.0])
            kind = k % 4
            if kind == 0:
                d = rng.uniform(0.05, 0.3, 3)
                o, c = armlab.CollisionBox(*d), coal.Box(*d)
            elif kind == 1:
                r = rng.uniform(0.03, 0.2)
                o, c = armlab.CollisionSphere(r), coal.Sphere(r)
            elif kind == 2:
                r, h = rng.uniform(0.03, 0.15), rng.uniform(0.1, 0.4)
                o, c = armlab.CollisionCylinder(r, h), coal.Cylinder(r, h)
            else:
                r, h = rng.uniform(0.03, 0.15), rng.uniform(0.1, 0.4)
                o, c = armlab.CollisionCapsule(r, h), coal.Capsule(r, h)
            o.pose = T
            world.append(o)
            cworld.append((c, coal.Transform3s(T[:3, :3], T[:3, 3])))
        # Map armlab's joint order onto Pinocchio's configuration.
        # (a URDF mimic joint is folded by armlab into the joint it follows, as test_pinocchio).
        named = dict(zip(robot.joint_names, q))
        for name, (lead, mult, off) in mimic.items():
            named[name] = mult * named[lead] + off
        qp = pin.neutral(model)
        for j in range(1, model.njoints):
            qp[model.joints[j].idx_q] = named[model.names[j]]
        pin.updateGeometryPlacements(model, data, gmodel, gdata, qp)

        def side(name):
            if name.startswith("world:"):
                return [cworld[int(name[6:])]]
            return [(g, coal.Transform3s(gdata.oMg[i].homogeneous[:3, :3], gdata.oMg[i].homogeneous[:3, 3]))
                    for i, g in geoms.get(name, [])]

        pairs = robot.distances(q, world)
        (s, w), sep, _ = robot.check_collision(q, world, exhaustive=True)
        for p in pairs:
            best, hit = np.inf, False
            for ga, ta in side(p["a"]):
                for gb, tb in side(p["b"]):
                    r = coal.DistanceResult()
                    best = min(best, coal.distance(ga, ta, gb, tb, req, r))
                    cr = coal.CollisionResult()
                    hit |= coal.collide(ga, ta, gb, tb, coal.CollisionRequest(), cr) > 0
            if best > 1e-4:
                assert p["distance"] == pytest.approx(best, abs=1e-5), (p["a"], p["b"])
                assert not hit
            if abs(best) > 1e-4:
                # check_collision's entry: the distance, or NaN where coal finds contact.
                ia = names.index(p["a"]) if p["a"] in names else len(sep) - 1
                ib = len(names) + int(p["b"][6:]) if p["b"].startswith("world:") else (
                    names.index(p["b"]) if p["b"] in names else len(sep) - 1)
                assert np.isnan(sep[ia, ib]) == hit, (p["a"], p["b"])
            checked += 1
    assert checked > 100
