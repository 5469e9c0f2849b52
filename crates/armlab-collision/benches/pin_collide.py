"""Times Pinocchio's computeCollisions and computeDistances on the scene that
`cargo bench -p armlab-collision --bench collide` writes (target/collide-bench-scene.json):
the Panda of example-robot-data, its meshes as convex hulls (as armlab uses them), every
collision pair less the SRDF's disabled pairs, the same world objects and configurations.

Run with conformance/.venv/bin/python (scripts/setup.d/30-urdf.sh). The times include the
Python call into Pinocchio (a few hundred ns), which is stated beside them.
"""

import json
import os
import sys
import time

import coal
import numpy as np
import pinocchio as pin

ROOT = os.path.join(os.path.dirname(__file__), "..", "..", "..")


def shape(o):
    k, d = o["kind"], o["dims"]
    return coal.Box(*d) if k == "Box" else coal.Cylinder(d[0], d[1])


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "collide-bench-scene.json")
    job = json.load(open(path))
    model = pin.buildModelFromUrdf(job["urdf"])
    gm = pin.buildGeomFromUrdf(model, job["urdf"], pin.COLLISION, package_dirs=job["package_dirs"])
    for go in gm.geometryObjects:
        g = go.geometry
        if isinstance(g, coal.BVHModelBase):
            g.buildConvexRepresentation(False)
            go.geometry = g.convex
    nrobot = len(gm.geometryObjects)
    for i, o in enumerate(job["world"]):
        m = np.asarray(o["pose"]).reshape(4, 4)
        gm.addGeometryObject(pin.GeometryObject(f"world:{i}", 0, 0, pin.SE3(m[:3, :3], m[:3, 3]), shape(o)))
    gm.addAllCollisionPairs()
    pin.removeCollisionPairs(model, gm, job["srdf"])
    # World objects are never checked against each other.
    for p in list(gm.collisionPairs):
        if p.first >= nrobot and p.second >= nrobot:
            gm.removeCollisionPair(p)
    data = model.createData()
    gd = pin.GeometryData(gm)
    qs = []
    for c in job["configs"]:
        q = pin.neutral(model)
        for j in range(1, model.njoints):
            q[model.joints[j].idx_q] = c[model.names[j]]
        qs.append(q)
    print(f"pinocchio {pin.__version__}: {nrobot} robot geometries, {len(gm.collisionPairs)} pairs")

    def timeit(f, reps=20):
        best = np.inf
        for _ in range(reps):
            t0 = time.perf_counter()
            for q in qs:
                f(q)
            best = min(best, (time.perf_counter() - t0) / len(qs))
        return best * 1e6

    hits = sum(pin.computeCollisions(model, data, gm, gd, q, True) for q in qs)
    t_first = timeit(lambda q: pin.computeCollisions(model, data, gm, gd, q, True))
    t_all = timeit(lambda q: pin.computeCollisions(model, data, gm, gd, q, False))
    t_dist = timeit(lambda q: pin.computeDistances(model, data, gm, gd, q), reps=5)
    t_call = timeit(lambda q: pin.neutral(model))
    print(f"{hits} of {len(qs)} configurations collide")
    print(f"computeCollisions (stop at first): {t_first:.2f} us")
    print(f"computeCollisions (all pairs):     {t_all:.2f} us")
    print(f"computeDistances (all pairs):      {t_dist:.2f} us")
    print(f"(a bare Python call into Pinocchio, pin.neutral: {t_call:.2f} us)")


if __name__ == "__main__":
    main()
