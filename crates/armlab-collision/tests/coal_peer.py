"""The coal/Pinocchio side of armlab-collision's comparison (tests/suite/coal.rs runs it).

Reads a JSON job on stdin: {"urdf", "package_dirs", "cases": [{"q": {joint: value},
"world": [{"kind", "dims", "pose"}], "pairs": [[a, b], ...]}]}. Pinocchio builds the model and
its COLLISION geometry from the URDF (meshes through assimp), every mesh is replaced by its convex
hull (coal's buildConvexRepresentation, qhull), and for every pair (a link name, and a link name
or "world:<i>") it reports the smallest coal distance over the two sides' geometries (signed:
negative when they overlap) and whether coal's collide finds contact. World objects are coal
shapes: Box (full sides), Sphere, Cylinder and Capsule (radius, length along z, centred). Writes
one JSON list per case on stdout.
"""

import json
import sys

import coal
import numpy as np
import pinocchio as pin


def shape(o):
    k, d = o["kind"], o["dims"]
    if k == "Box":
        return coal.Box(d[0], d[1], d[2])
    if k == "Sphere":
        return coal.Sphere(d[0])
    if k == "Cylinder":
        return coal.Cylinder(d[0], d[1])
    if k == "Capsule":
        return coal.Capsule(d[0], d[1])
    raise ValueError(k)


def tf(m):
    m = np.asarray(m, dtype=float).reshape(4, 4)
    return coal.Transform3s(m[:3, :3], m[:3, 3])


def support(g, t, n):
    """The largest n . x over shape g at transform t, or None for a shape not handled."""
    R, p = t.getRotation(), t.getTranslation()
    m = R.T @ n
    if isinstance(g, coal.ConvexBase):
        pts = np.array([g.points(i) for i in range(g.num_points)])
        return float((pts @ m).max() + n @ p)
    if isinstance(g, coal.Box):
        return float(np.abs(m) @ g.halfSide + n @ p)
    if isinstance(g, coal.Sphere):
        return float(g.radius + n @ p)
    if isinstance(g, coal.Cylinder):
        return float(g.radius * np.hypot(m[0], m[1]) + g.halfLength * abs(m[2]) + n @ p)
    if isinstance(g, coal.Capsule):
        return float(g.radius + g.halfLength * abs(m[2]) + n @ p)
    return None


def duality_gap(ga, ta, gb, tb, p1, p2, d):
    """|p1 - p2| minus the separation that coal's own direction proves (None if unknown)."""
    if d <= 0:
        return None
    n = (np.asarray(p2) - np.asarray(p1)) / np.linalg.norm(np.asarray(p2) - np.asarray(p1))
    ha, hb = support(ga, ta, n), support(gb, tb, -n)
    if ha is None or hb is None:
        return None
    return float(d - (-hb - ha))


def main():
    job = json.load(sys.stdin)
    model = pin.buildModelFromUrdf(job["urdf"])
    gmodel = pin.buildGeomFromUrdf(model, job["urdf"], pin.COLLISION, package_dirs=job["package_dirs"])
    data = model.createData()
    gdata = pin.GeometryData(gmodel)
    geoms = {}
    for i, go in enumerate(gmodel.geometryObjects):
        g = go.geometry
        if isinstance(g, coal.BVHModelBase):
            g.buildConvexRepresentation(False)
            g = g.convex
        link = model.frames[go.parentFrame].name
        geoms.setdefault(link, []).append((i, g))
    dreq = coal.DistanceRequest()
    dreq.gjk_tolerance = 1e-10
    out = []
    for case in job["cases"]:
        q = pin.neutral(model)
        for j in range(1, model.njoints):
            q[model.joints[j].idx_q] = case["q"][model.names[j]]
        pin.updateGeometryPlacements(model, data, gmodel, gdata, q)
        world = [(shape(o), tf(o["pose"])) for o in case["world"]]

        def side(name):
            if name.startswith("world:"):
                return [world[int(name[6:])]]
            return [(g, tf(gdata.oMg[i].homogeneous)) for i, g in geoms.get(name, [])]

        res = []
        for a, b in case["pairs"]:
            best, hit, gap = np.inf, False, None
            for ga, ta in side(a):
                for gb, tb in side(b):
                    r = coal.DistanceResult()
                    d = coal.distance(ga, ta, gb, tb, dreq, r)
                    if d < best:
                        best = d
                        gap = duality_gap(ga, ta, gb, tb, r.getNearestPoint1(), r.getNearestPoint2(), d)
                    cr = coal.CollisionResult()
                    if coal.collide(ga, ta, gb, tb, coal.CollisionRequest(), cr) > 0:
                        hit = True
            res.append({"a": a, "b": b, "distance": best, "collide": hit, "gap": gap})
        out.append(res)
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
