"""Reference values for armlab::traj from independent peers: SciPy and Robotics Toolbox for
Python (RTB). Run by crates/armlab/tests/suite/traj_peers.rs as

    python traj_peers.py CASES.json OUT.json

CASES.json is {"cases": [{"name": ..., "kind": ..., ...}, ...]} (inputs only, written by the
Rust test); OUT.json gets {"versions": {...}, "results": {name: {"q": rows, "qd": rows,
"qdd": rows}}} with one row per dimension and one column per sample (for "slerp": {"r": [3x3
per sample]}). Nothing here knows armlab's answers.
"""

import json
import sys

import numpy as np
import roboticstoolbox as rtb
import scipy
from scipy.interpolate import BPoly, BSpline, CubicHermiteSpline, CubicSpline
from scipy.spatial.transform import Rotation, Slerp


def rows(a):
    """(m, n) samples-by-dimension array -> n rows of m values."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    return a.T.tolist()


def derivs(f, t):
    return {"q": rows(f(t)), "qd": rows(f(t, 1)), "qdd": rows(f(t, 2))}


def cubic_clamped(c):
    # SciPy's C2 cubic spline with the first derivative given at both ends ("clamped").
    y = np.asarray(c["wpts"]).T
    cs = CubicSpline(c["tpts"], y, bc_type=((1, c["v_start"]), (1, c["v_end"])))
    return derivs(cs, np.asarray(c["t"]))


def cubic_hermite(c):
    y = np.asarray(c["wpts"]).T
    dy = np.asarray(c["vel"]).T
    return derivs(CubicHermiteSpline(c["tpts"], y, dy), np.asarray(c["t"]))


def quintic_bpoly(c):
    # Bernstein-basis piecewise polynomial matching value, first and second derivative at every
    # break point: the piecewise quintic Hermite interpolant.
    w, v, a = (np.asarray(c[k]) for k in ("wpts", "vel", "acc"))
    t = np.asarray(c["t"])
    out = {"q": [], "qd": [], "qdd": []}
    for i in range(w.shape[0]):
        yi = [[w[i, k], v[i, k], a[i, k]] for k in range(w.shape[1])]
        bp = BPoly.from_derivatives(c["tpts"], yi)
        for key, d in (("q", 0), ("qd", 1), ("qdd", 2)):
            out[key].append(bp(t, d).tolist())
    return out


def quintic_closed_form(c):
    # Per segment, the 6x6 system of the quintic's boundary conditions solved by LAPACK in
    # normalised time tau = (t - t_j) / h, evaluated with polyval.
    w, v, a = (np.asarray(c[k]) for k in ("wpts", "vel", "acc"))
    tp = np.asarray(c["tpts"])
    t = np.asarray(c["t"])
    X = np.array(
        [
            [0, 0, 0, 0, 0, 1],
            [1, 1, 1, 1, 1, 1],
            [0, 0, 0, 0, 1, 0],
            [5, 4, 3, 2, 1, 0],
            [0, 0, 0, 2, 0, 0],
            [20, 12, 6, 2, 0, 0],
        ],
        dtype=float,
    )
    seg = np.clip(np.searchsorted(tp, t, side="right") - 1, 0, len(tp) - 2)
    out = {"q": [], "qd": [], "qdd": []}
    for i in range(w.shape[0]):
        q, qd, qdd = (np.empty(len(t)) for _ in range(3))
        for j in range(len(tp) - 1):
            h = tp[j + 1] - tp[j]
            rhs = [w[i, j], w[i, j + 1], v[i, j] * h, v[i, j + 1] * h, a[i, j] * h * h, a[i, j + 1] * h * h]
            co = np.linalg.solve(X, rhs)
            d1 = np.polyder(co)
            d2 = np.polyder(d1)
            m = seg == j
            tau = (t[m] - tp[j]) / h
            q[m] = np.polyval(co, tau)
            qd[m] = np.polyval(d1, tau) / h
            qdd[m] = np.polyval(d2, tau) / h**2
        out["q"].append(q.tolist())
        out["qd"].append(qd.tolist())
        out["qdd"].append(qdd.tolist())
    return out


def traj_out(tg):
    return {"q": rows(tg.q), "qd": rows(tg.qd), "qdd": rows(tg.qdd)}


def rtb_jtraj(c):
    return traj_out(rtb.jtraj(c["q0"], c["qf"], np.asarray(c["t"]), c["qd0"], c["qd1"]))


def rtb_quintic(c):
    return traj_out(rtb.quintic(c["q0"], c["qf"], np.asarray(c["t"]), c["qd0"], c["qdf"]))


def rtb_trapezoidal(c):
    return traj_out(rtb.trapezoidal(c["q0"], c["qf"], np.asarray(c["t"]), c["V"]))


def bspline(c):
    ctrl = np.asarray(c["ctrl"]).T
    p = ctrl.shape[0]
    t0, tf = c["t_interval"]
    spans = p - 3
    interior = [t0 + (tf - t0) * k / spans for k in range(1, spans)]
    knots = np.r_[[t0] * 4, interior, [tf] * 4]
    bs = BSpline(knots, ctrl, 3)
    t = np.asarray(c["t"])
    return {"q": rows(bs(t)), "qd": rows(bs.derivative(1)(t)), "qdd": rows(bs.derivative(2)(t))}


def slerp(c):
    rot = Rotation.from_matrix([c["r0"], c["rf"]])
    s = Slerp(c["t_interval"], rot)
    return {"r": s(np.asarray(c["t"])).as_matrix().tolist()}


KINDS = {
    "cubic_clamped": cubic_clamped,
    "cubic_hermite": cubic_hermite,
    "quintic_bpoly": quintic_bpoly,
    "quintic_closed_form": quintic_closed_form,
    "rtb_jtraj": rtb_jtraj,
    "rtb_quintic": rtb_quintic,
    "rtb_trapezoidal": rtb_trapezoidal,
    "bspline": bspline,
    "slerp": slerp,
}


def main():
    with open(sys.argv[1]) as f:
        cases = json.load(f)["cases"]
    results = {c["name"]: KINDS[c["kind"]](c) for c in cases}
    versions = {"numpy": np.__version__, "scipy": scipy.__version__, "roboticstoolbox": rtb.__version__}
    with open(sys.argv[2], "w") as f:
        json.dump({"versions": versions, "results": results}, f)


if __name__ == "__main__":
    main()
