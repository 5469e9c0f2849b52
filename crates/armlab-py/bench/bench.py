#!/usr/bin/env python3
"""armlab's Python module beside Pinocchio's Python bindings and Robotics Toolbox for Python.

Run by hand (not part of CI), in a venv that has armlab, numpy, `pin` and (optionally)
`roboticstoolbox-python`:

    python crates/armlab-py/bench/bench.py [--n 10000] [--json out.json]

Robot: the Mover6 (robots/mover6.urdf, the lab's geometry). armlab uses its built-in `mover6`
(same geometry, the real arm's driver limits); Pinocchio and the toolbox load the URDF. Poses:
the link6 poses of N seeded random configurations within the driver limits, the same poses for
every library. IK starts from the home configuration, weights 1, tolerance as each library's
default (armlab: pose error norm < 1e-6; Pinocchio: a damped least-squares loop written
here in Python over pin's FK, Jacobian, log6 and integrate, as Pinocchio's own IK example does,
stopping at |log6| < 1e-6; the toolbox: its C++ `ik_LM`, tol 1e-6). Success is re-checked
for every library by armlab's FK: position error < 1e-5 m and rotation error < 1e-4 rad.

Per call: the median over repeated calls of one function call from Python. Batch: one
`fk_many` / `ik_many` call over N (armlab) against a Python loop of N calls (the peers have no
batch call). Threads: `fk_many` / `ik_many` with `threads=1` and `threads=2` in the same process,
interleaved, best of `--repeats` rounds, with the CPU time of each best run and the load
average (`--threads-only` runs just this).
"""

import argparse
import datetime
import json
import os
import platform
import time

import numpy as np

import armlab

HERE = os.path.dirname(os.path.abspath(__file__))
URDF = os.path.normpath(os.path.join(HERE, "..", "..", "..", "robots", "mover6.urdf"))


def per_call(f, items, min_time=0.3):
    """Median seconds per call of f(item) over `items`, repeated until min_time has passed."""
    times = []
    t_end = time.perf_counter() + min_time
    k = 0
    while time.perf_counter() < t_end or k < len(items):
        it = items[k % len(items)]
        t0 = time.perf_counter()
        f(it)
        times.append(time.perf_counter() - t0)
        k += 1
    return float(np.median(times))


def once(f):
    t0 = time.perf_counter()
    r = f()
    return time.perf_counter() - t0, r


def reached(robot, q, T):
    A = robot.get_transform(np.ascontiguousarray(q, dtype=np.float64), "link6")
    dp = np.linalg.norm(A[:3, 3] - T[:3, 3])
    c = (np.trace(A[:3, :3].T @ T[:3, :3]) - 1) / 2
    return dp < 1e-5 and np.arccos(np.clip(c, -1, 1)) < 1e-4


FK_CALLS = 20


def pool_schedstat(k):
    """{thread name: (seconds on a CPU, seconds runnable but waiting for one)} of the threads of
    armlab's `threads=k` pool (named armlab-k-i), from Linux's /proc/self/task/*/schedstat;
    empty elsewhere."""
    out = {}
    try:
        tids = os.listdir("/proc/self/task")
    except OSError:
        return out
    for tid in tids:
        try:
            with open(f"/proc/self/task/{tid}/comm") as f:
                name = f.read().strip()
            if name.startswith(f"armlab-{k}-"):
                with open(f"/proc/self/task/{tid}/schedstat") as f:
                    run, wait = f.read().split()[:2]
                out[name] = (int(run) * 1e-9, int(wait) * 1e-9)
        except OSError:
            pass
    return out


def thread_scaling(robot, Q, Ts, repeats):
    """fk_many (FK_CALLS calls, per call) / ik_many over all of Q / Ts with threads=1 and
    threads=2, interleaved (so a
    change in the machine's load hits both alike), `repeats` rounds. For the best wall time of
    each: the process's CPU time and, per pool thread, its time on a CPU and its time runnable
    but waiting for a CPU (what other processes took); and the load average before and after."""
    load_before = os.getloadavg()
    best = {}
    for _ in range(repeats):
        for k in (1, 2):
            # One fk_many over 10,000 takes milliseconds: time FK_CALLS calls back to back and
            # report the time per call (the per-thread times too), so that a single scheduling
            # hiccup does not decide the figure.
            for what, calls, f in (("fk_many", FK_CALLS, lambda: robot.fk_many(Q, "link6", threads=k)),
                                   ("ik_many", 1, lambda: robot.ik_many("link6", Ts, threads=k))):
                s0 = pool_schedstat(k)
                c0 = time.process_time()
                t, _ = once(lambda: [f() for _ in range(calls)])
                t /= calls
                cpu = (time.process_time() - c0) / calls
                s1 = pool_schedstat(k)
                per = {n: ((s1[n][0] - s0.get(n, (0, 0))[0]) / calls, (s1[n][1] - s0.get(n, (0, 0))[1]) / calls)
                       for n in s1}
                if t < best.get((what, k), {"wall": float("inf")})["wall"]:
                    best[(what, k)] = {"wall": t, "cpu": cpu, "threads": per}
    out = {str(k): {w: best[(w, k)] for w in ("fk_many", "ik_many")} for k in (1, 2)}
    out["load_before"], out["load_after"], out["repeats"] = load_before, os.getloadavg(), repeats
    return out


def pin_setup():
    import pinocchio as pin
    model = pin.buildModelFromUrdf(URDF)
    data = model.createData()
    fid = model.getFrameId("link6", pin.FrameType.BODY)

    def q_pin(q):
        # Continuous joints: (cos, sin) per joint.
        out = np.empty(12)
        out[0::2], out[1::2] = np.cos(q), np.sin(q)
        return out

    def fk(qp):
        pin.framesForwardKinematics(model, data, qp)
        return data.oMf[fid].homogeneous

    def ik(T, q0p, iters=1000, eps=1e-6, damp=1e-12, dt=1.0):
        target = pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
        qp = q0p.copy()
        for it in range(iters):
            pin.framesForwardKinematics(model, data, qp)
            err = pin.log6(data.oMf[fid].actInv(target)).vector
            if np.linalg.norm(err) < eps:
                return qp, True, it
            J = pin.computeFrameJacobian(model, data, qp, fid, pin.ReferenceFrame.LOCAL)
            J = -pin.Jlog6(data.oMf[fid].actInv(target)) @ J
            v = -J.T @ np.linalg.solve(J @ J.T + damp * np.eye(6), err)
            qp = pin.integrate(model, qp, v * dt)
        return qp, False, iters

    def q_back(qp):
        return np.arctan2(qp[1::2], qp[0::2])

    return pin.__version__, q_pin, fk, ik, q_back


def rtb_setup():
    import warnings

    import roboticstoolbox as rtb
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        robot = rtb.Robot.URDF(URDF)
    ets = robot.ets(end="link6")

    def fk(q):
        return ets.eval(q)

    def ik(T, q0):
        sol = ets.ik_LM(T, q0=q0, ilimit=100, slimit=100, tol=1e-6, joint_limits=False)
        return sol.q, bool(sol.success), sol.iterations

    return rtb.__version__, fk, ik


def print_threads(thr, n):
    one, two = thr["1"], thr["2"]
    for w in ("fk_many", "ik_many"):
        print(f"{w} over {n}, threads 1 -> 2: {one[w]['wall'] / two[w]['wall']:.2f}x "
              f"(1: {one[w]['wall'] * 1e3:.1f} ms wall, {one[w]['cpu'] * 1e3:.1f} ms CPU; "
              f"2: {two[w]['wall'] * 1e3:.1f} ms wall, {two[w]['cpu'] * 1e3:.1f} ms CPU)")
        for k, r in (("1", one[w]), ("2", two[w])):
            if r["threads"]:
                cells = ", ".join(f"{name} ran {run * 1e3:.1f} ms, waited {wait * 1e3:.1f} ms"
                                  for name, (run, wait) in sorted(r["threads"].items()))
                print(f"    threads={k}: {cells}")
        if one[w]["threads"] and two[w]["threads"]:
            # Without the waits (the time other processes held the CPUs), the batch would take
            # as long as its busiest thread ran: the scaling the code allows on free cores.
            r1 = max(run for run, _ in one[w]["threads"].values())
            r2 = max(run for run, _ in two[w]["threads"].values())
            print(f"    busiest thread's time on a CPU: 1 -> 2 threads {r1 / r2:.2f}x "
                  f"({r1 * 1e3:.1f} -> {r2 * 1e3:.1f} ms); not a wall time")
    print(f"best of {thr['repeats']} interleaved rounds; load average before "
          f"{'/'.join(f'{x:.2f}' for x in thr['load_before'])}, after {'/'.join(f'{x:.2f}' for x in thr['load_after'])}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--json")
    ap.add_argument("--threads-only", action="store_true", help="only the 1 vs 2 thread scaling")
    ap.add_argument("--repeats", type=int, default=5, help="rounds of the thread scaling")
    a = ap.parse_args()
    n = a.n
    robot = armlab.load("mover6")
    home = robot.home_configuration()
    Q = np.array([robot.random_configuration(seed=s) for s in range(n)])
    Ts = robot.fk_many(Q, "link6")
    if a.threads_only:
        thr = thread_scaling(robot, Q, Ts, a.repeats)
        print_threads(thr, n)
        if a.json:
            with open(a.json, "w") as f:
                json.dump({"date": datetime.date.today().isoformat(), "n": n, "threads": thr}, f, indent=1)
        return
    few = list(range(min(n, 1000)))
    res = {"date": datetime.date.today().isoformat(), "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.platform()}",
           "python": platform.python_version(), "n": n, "rows": {}}
    rows = res["rows"]

    # armlab.
    rows["armlab"] = {
        "get_transform": per_call(lambda i: robot.get_transform(Q[i], "link6"), few),
        "inverse_kinematics": per_call(lambda i: robot.inverse_kinematics("link6", Ts[i], initial_guess=home), few),
    }
    rows["armlab"]["fk_many"] = min(once(lambda: robot.fk_many(Q, "link6"))[0] for _ in range(5))
    t, (Qs, infos) = once(lambda: robot.ik_many("link6", Ts, initial_guess=home))
    rows["armlab"]["ik_many"] = min(t, once(lambda: robot.ik_many("link6", Ts, initial_guess=home))[0])
    rows["armlab"]["ik_success"] = float(np.mean([reached(robot, Qs[i], Ts[i]) for i in range(n)]))

    # Pinocchio.
    try:
        ver, q_pin, fk, ik, q_back = pin_setup()
        Qp = [q_pin(q) for q in Q]
        home_p = q_pin(home)
        for i in few[:5]:
            assert np.allclose(fk(Qp[i]), Ts[i], atol=1e-12)
        r = {"version": ver,
             "get_transform": per_call(lambda i: fk(Qp[i]), few),
             "inverse_kinematics": per_call(lambda i: ik(Ts[i], home_p), few[:200], min_time=0.1)}
        r["fk_many"], _ = once(lambda: [fk(qp) for qp in Qp])
        m = min(n, 1000)
        t, sols = once(lambda: [ik(Ts[i], home_p) for i in range(m)])
        r["ik_many"] = t * n / m
        r["ik_many_note"] = f"timed over {m} poses, scaled to {n}"
        r["ik_success"] = float(np.mean([reached(robot, q_back(s[0]), Ts[i]) for i, s in enumerate(sols)]))
        rows["pinocchio"] = r
    except ImportError as e:
        rows["pinocchio"] = {"error": str(e)}

    # Robotics Toolbox for Python.
    try:
        ver, fk, ik = rtb_setup()
        for i in few[:5]:
            assert np.allclose(fk(Q[i]), Ts[i], atol=1e-9), (fk(Q[i]), Ts[i])
        r = {"version": ver,
             "get_transform": per_call(lambda i: fk(Q[i]), few),
             "inverse_kinematics": per_call(lambda i: ik(Ts[i], home), few[:300], min_time=0.1)}
        r["fk_many"], _ = once(lambda: [fk(q) for q in Q])
        m = min(n, 2000)
        t, sols = once(lambda: [ik(Ts[i], home) for i in range(m)])
        r["ik_many"] = t * n / m
        r["ik_many_note"] = f"timed over {m} poses, scaled to {n}"
        r["ik_success"] = float(np.mean([reached(robot, s[0], Ts[i]) for i, s in enumerate(sols)]))
        rows["rtb"] = r
    except Exception as e:  # noqa: BLE001 - report why the toolbox is missing
        rows["rtb"] = {"error": f"{type(e).__name__}: {e}"}

    # Threads.
    res["threads"] = thread_scaling(robot, Q, Ts, a.repeats)

    a_ = rows["armlab"]
    print(f"{res['date']}  {res['machine']}  Python {res['python']}  N = {n}")
    print(f"{'':22}{'armlab':>20}{'pinocchio':>20}{'rtb':>20}")
    for key in ("get_transform", "inverse_kinematics", "fk_many", "ik_many", "ik_success"):
        cells = []
        for lib in ("armlab", "pinocchio", "rtb"):
            v = rows.get(lib, {}).get(key)
            if v is None:
                cells.append("-")
            elif key == "ik_success":
                cells.append(f"{100 * v:.2f} %")
            else:
                ratio = "" if lib == "armlab" else f" ({v / a_[key]:.1f}x)"
                cells.append((f"{v * 1e6:.2f} us" if v < 1e-2 else f"{v * 1e3:.1f} ms") + ratio)
        print(f"{key:22}" + "".join(f"{c:>20}" for c in cells))
    for lib in ("pinocchio", "rtb"):
        if "error" in rows[lib]:
            print(f"{lib}: not measured: {rows[lib]['error']}")
    print_threads(res["threads"], n)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
