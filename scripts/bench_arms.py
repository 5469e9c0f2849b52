#!/usr/bin/env python3
"""armlab's numeric IK beside TRAC-IK on more arms, on the peer-bench kit's protocol (issue #14).

Usage: bench_arms.py ARMLAB OUTDIR ARM [N] [ROUNDS]
  ARMLAB  the armlab binary (release build)
  OUTDIR  where the arm's poses.json and raw results go (under target/peer-bench)
  ARM     ur5 | panda (descriptions from PyPI example-robot-data in this Python's environment)
  N       poses (default 10000); ROUNDS interleaved rounds of both solvers (default 3)

The protocol is the kit's, carried over to another description:
- q ~ U(lower, upper) of every joint of the model (numpy default_rng, the kit's seed 20240601),
  target T = the tip's pose in the root link's frame by Pinocchio's FK;
- IK from q = 0, clamped into the limits where 0 is outside them (the Panda's joint 4 and 6);
- a success is the solver saying so and Pinocchio's FK of its answer within 1e-4 m and 1e-4 rad
  of the target, inside the limits;
- TRAC-IK (PyPI pytracik) as the kit runs it: Speed, eps 1e-5, 5 ms timeout; armlab through
  `armlab bench --poses` (its default BFGS and LM, MATLAB's defaults).
Prints one markdown table (medians over the rounds) with the ratios; writes OUTDIR/ARM/*.json.
"""
import glob
import json
import os
import statistics
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytracik

SEED = 20240601
TOL = 1e-4
ARMS = {
    # arm: (file under example-robot-data/robots, root link, tip link)
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "world", "tool0"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_link0", "panda_link8"),
}


def robots_dir():
    hits = glob.glob(os.path.join(sys.prefix, "lib", "python3*", "site-packages", "cmeel.prefix",
                                  "share", "example-robot-data", "robots"))
    if not hits:
        sys.exit("bench_arms: example-robot-data is not installed in " + sys.prefix)
    return hits[0]


def quat_xyzw(r):
    q = pin.Quaternion(r)
    return q.x, q.y, q.z, q.w


def main():
    armlab, outdir, arm = sys.argv[1], sys.argv[2], sys.argv[3]
    n = int(sys.argv[4]) if len(sys.argv) > 4 else 10000
    rounds = int(sys.argv[5]) if len(sys.argv) > 5 else 3
    rel, root, tip = ARMS[arm]
    urdf = os.path.join(robots_dir(), rel)
    text = open(urdf).read()
    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    fid = model.getFrameId(tip)
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    # Mimic joints (the Panda's second finger) are not variables of armlab's configuration:
    # Pinocchio gets them from their source, the poses file leaves them out.
    mimic = {}
    for j in ET.fromstring(text).iter("joint"):
        m = j.find("mimic")
        if m is not None:
            mimic[j.get("name")] = (m.get("joint"), float(m.get("multiplier", 1)),
                                    float(m.get("offset", 0)))
    qi = {model.names[j]: model.joints[j].idx_q for j in range(1, model.njoints)
          if model.joints[j].nq == 1}
    keep = [qi[name] for name in model.names[1:] if name in qi and name not in mimic]
    rng = np.random.default_rng(SEED)
    Q = rng.uniform(lo, hi, size=(n, model.nq))
    for name, (src, mul, off) in mimic.items():
        Q[:, qi[name]] = mul * Q[:, qi[src]] + off
    T = []
    for q in Q:
        pin.framesForwardKinematics(model, data, q)
        T.append(data.oMf[fid].homogeneous.copy())
    d = os.path.join(outdir, arm)
    os.makedirs(d, exist_ok=True)
    poses = os.path.join(d, "poses.json")
    with open(poses, "w") as fh:
        json.dump({"q": Q[:, keep].tolist(), "T": [t.tolist() for t in T], "urdf": urdf,
                   "base": root, "tip": tip, "seed": SEED}, fh)

    # The chain TRAC-IK solves: the joints supporting the tip, root to tip, in the model's order.
    chain = [j for j in model.supports[model.frames[fid].parentJoint] if j != 0]
    idx = [model.joints[j].idx_q for j in chain]
    # KDL refuses a root link with an inertia (the Panda's panda_link0) and then solves nothing:
    # hang the description from a massless link, as KDL's own message advises.
    kdl_text = text
    root_el = ET.fromstring(text).find(f"link[@name='{root}']")
    if root_el is not None and root_el.find("inertial") is not None:
        head = text.index(">", text.index("<robot")) + 1
        kdl_text = (text[:head] + f'<link name="bench_root"/><joint name="bench_root_joint" '
                    f'type="fixed"><parent link="bench_root"/><child link="{root}"/></joint>'
                    + text[head:])
    solver = pytracik.TRAC_IK(root, tip, kdl_text, 0.005, 1e-5, pytracik.SolveType.Speed)
    assert pytracik.get_num_joints(solver) == len(chain), "chain length"
    # pytracik 0.0.3 reads the Panda's limits as zeros (its <safety_controller> elements): give it
    # the description's limits, as every other solver here sees them.
    pytracik.set_joint_limits(solver, lo[idx].tolist(), hi[idx].tolist())
    assert np.allclose(pytracik.get_joint_lower_bounds(solver), lo[idx]), "TRAC-IK limits"
    seed = np.clip(np.zeros(model.nq), lo, hi)[idx]
    args = [tuple(float(v) for v in t[:3, 3]) + quat_xyzw(t[:3, :3]) for t in T]

    def verified(qc, t):
        q = np.clip(np.zeros(model.nq), lo, hi)
        q[idx] = qc
        if not (np.all(np.isfinite(q)) and np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)):
            return False
        pin.framesForwardKinematics(model, data, q)
        m = data.oMf[fid]
        dp = np.linalg.norm(m.translation - t[:3, 3])
        c = (np.trace(m.rotation.T @ t[:3, :3]) - 1.0) / 2.0
        return dp < TOL and float(np.arccos(np.clip(c, -1.0, 1.0))) < TOL

    trac, arm_runs = [], []
    for r in range(rounds):
        times, ok = np.empty(n), 0
        for i, a in enumerate(args):
            t0 = time.perf_counter_ns()
            res = pytracik.ik(solver, seed, *a)
            times[i] = (time.perf_counter_ns() - t0) / 1e3
            if res[0] >= 0 and verified(np.asarray(res[1:]), T[i]):
                ok += 1
        trac.append({"rate": ok / n, "median_us": float(np.median(times)),
                     "mean_us": float(times.mean())})
        share = os.path.dirname(robots_dir())
        out = subprocess.run([armlab, "bench", urdf, "--package", "example-robot-data=" + share,
                              "--body", tip, "--poses", poses, "--initial-guess", "zero",
                              "--json"], capture_output=True, text=True)
        if out.returncode != 0:
            sys.exit("bench_arms: armlab bench failed: " + out.stderr.strip())
        arm_runs.append(json.loads(out.stdout))
        with open(os.path.join(d, f"armlab_round{r + 1}.json"), "w") as fh:
            fh.write(out.stdout)
    with open(os.path.join(d, "tracik.json"), "w") as fh:
        json.dump(trac, fh)

    med = statistics.median
    t_rate, t_med = med(x["rate"] for x in trac), med(x["median_us"] for x in trac)
    t_mean = med(x["mean_us"] for x in trac)
    print(f"\n### {arm} ({model.nq} joints in the model, {len(chain)} on the path to `{tip}`),"
          f" {n} poses, IK from q = 0 clamped into the limits, medians of {rounds} rounds\n")
    print("| solver | verified success | false successes | median | mean | median vs TRAC-IK |")
    print("|---|---|---|---|---|---|")
    print(f"| TRAC-IK (Speed, 5 ms) | {100 * t_rate:.2f} % | - | {t_med:.1f} us | {t_mean:.1f} us"
          " | 1 |")
    # The closed form where the arm has one (the UR5: the three-parallel family).
    for name in ("bfgs", "lm", "analytic"):
        ss = [s for run in arm_runs for s in run["solvers"] if s["solver"] == name]
        if not ss:
            continue
        rate = med(s["verified_rate"] for s in ss)
        fs = max(s["false_successes"] for s in ss)
        m, mean = med(s["median_us"] for s in ss), med(s["mean_us"] for s in ss)
        print(f"| armlab {name} | {100 * rate:.2f} % | {fs} | {m:.1f} us | {mean:.1f} us |"
              f" {t_med / m:.1f}x faster |")


if __name__ == "__main__":
    main()
