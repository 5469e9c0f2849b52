"""Compares armlab's URDF import with Pinocchio on every URDF of example-robot-data.

Run through conformance/run.sh, which makes the virtual environment and builds the probe.
For each URDF: Pinocchio builds a fixed-base model (no root joint, mimic joints as ordinary
joints); armlab's probe imports the same file and reports, at seeded random configurations,
every link's pose and base-frame Jacobian. Both must agree to TOL on every link.

Conventions bridged here:
- Pinocchio's Jacobian rows are [v; w]; armlab's are [w; v]. Pinocchio's LOCAL_WORLD_ALIGNED
  frame Jacobian (velocity of the frame origin, world axes) is armlab's base-frame Jacobian.
- A continuous joint in Pinocchio has nq=2 (cos, sin) and nv=1.
- A mimic joint is an independent joint in Pinocchio's model (mimic=False); armlab folds it into
  the column of the joint it follows: J_armlab[:, k] = J_pin[:, k] + sum multiplier * J_pin[:, m].
"""

import glob
import json
import os
import subprocess
import sys

import numpy as np
import pinocchio as pin

TOL = 1e-9
SAMPLES = int(os.environ.get("CONFORMANCE_SAMPLES", "10"))
SEED = 20261214


def share_dir():
    hits = glob.glob(os.path.join(sys.prefix, "lib", "python*", "site-packages", "cmeel.prefix",
                                  "share", "example-robot-data"))
    if not hits:
        sys.exit("example-robot-data is not installed in this environment")
    return hits[0]


def pin_config(model, values):
    q = pin.neutral(model)
    for j in range(1, model.njoints):
        name = model.names[j]
        jm = model.joints[j]
        if name not in values:
            raise ValueError(f"Pinocchio joint '{name}' has no armlab value")
        v = values[name]
        if jm.nq == 1:
            q[jm.idx_q] = v
        elif jm.nq == 2 and jm.nv == 1:
            q[jm.idx_q] = np.cos(v)
            q[jm.idx_q + 1] = np.sin(v)
        else:
            raise ValueError(f"joint '{name}' ({jm.shortname()}) has nq={jm.nq}")
    return q


def compare(path, probe, pkg_dir):
    """Returns (status, detail): status is 'agree', 'refused', 'disagree' or 'pinocchio-fails'."""
    out = subprocess.run([probe, path, pkg_dir, str(SAMPLES), str(SEED)],
                         capture_output=True, text=True)
    if out.returncode != 0:
        return "disagree", f"probe crashed: {out.stderr.strip()[-300:]}"
    res = json.loads(out.stdout)
    if not res["ok"]:
        return "refused", res["error"]
    try:
        model = pin.buildModelFromUrdf(path)
    except Exception as e:  # noqa: BLE001 - any parser failure is reported
        return "pinocchio-fails", str(e).splitlines()[0]
    data = model.createData()
    q_names = res["q_names"]
    mimic = res["mimic"]
    jid = {model.names[j]: j for j in range(1, model.njoints)}
    if set(jid) != set(res["samples"][0]["values"]) if res["samples"] else set(jid):
        return "disagree", "different moving joints"
    worst_t = worst_j = 0.0
    for s in res["samples"]:
        q = pin_config(model, s["values"])
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q)
        links = s["links"]
        body_frames = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        if set(body_frames) != set(links):
            only_pin = sorted(set(body_frames) - set(links))[:5]
            only_arm = sorted(set(links) - set(body_frames))[:5]
            return "disagree", f"different links: only Pinocchio {only_pin}, only armlab {only_arm}"
        nq = len(q_names)
        for name, got in links.items():
            fid = model.getFrameId(name, pin.FrameType.BODY)
            t_pin = data.oMf[fid].homogeneous
            t_arm = np.array(got["T"]).reshape(4, 4)
            worst_t = max(worst_t, float(np.abs(t_pin - t_arm).max()))
            j6 = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            j_pin = np.vstack([j6[3:6, :], j6[0:3, :]])  # [v; w] -> [w; v]
            j_exp = np.zeros((6, nq))
            for k, qn in enumerate(q_names):
                j_exp[:, k] = j_pin[:, model.joints[jid[qn]].idx_v]
            for m, (target, mult, _off) in mimic.items():
                j_exp[:, q_names.index(target)] += mult * j_pin[:, model.joints[jid[m]].idx_v]
            j_arm = np.array(got["J"]).reshape(6, nq) if nq else np.zeros((6, 0))
            if nq:
                worst_j = max(worst_j, float(np.abs(j_exp - j_arm).max()))
    detail = (f"{len(links)} links, {len(q_names)} joints, {len(mimic)} mimic, "
              f"max |dT| {worst_t:.1e}, max |dJ| {worst_j:.1e}")
    if worst_t > TOL or worst_j > TOL:
        return "disagree", detail
    return "agree", detail


def one(probe, path, pkg_dir):
    """Child-process mode: Pinocchio crashes (it segfaults on some files) end only this process."""
    status, detail = compare(path, probe, pkg_dir)
    print(json.dumps([status, detail]))


def run_one(probe, path, pkg_dir):
    out = subprocess.run([sys.executable, __file__, "--one", probe, path, pkg_dir],
                         capture_output=True, text=True)
    if out.returncode != 0:
        # The probe ran first; re-run it alone to tell an armlab refusal from a Pinocchio crash.
        res = subprocess.run([probe, path, pkg_dir, "1", str(SEED)], capture_output=True, text=True)
        if res.returncode == 0 and not json.loads(res.stdout)["ok"]:
            return "refused", json.loads(res.stdout)["error"]
        return "pinocchio-fails", f"Pinocchio's parser crashed (exit status {out.returncode})"
    return tuple(json.loads(out.stdout.strip().splitlines()[-1]))


def main():
    if sys.argv[1] == "--one":
        one(*sys.argv[2:5])
        return 0
    probe = sys.argv[1]
    share = share_dir()
    pkg_dir = os.path.dirname(share)  # holds the package 'example-robot-data'
    urdfs = sorted(glob.glob(os.path.join(share, "robots", "**", "*.urdf"), recursive=True))
    tally = {}
    for path in urdfs:
        rel = os.path.relpath(path, os.path.join(share, "robots"))
        status, detail = run_one(probe, path, pkg_dir)
        tally.setdefault(status, []).append(rel)
        print(f"{status:16} {rel}: {detail}", flush=True)
    print()
    print(f"URDF files: {len(urdfs)}")
    for status in ("agree", "refused", "disagree", "pinocchio-fails"):
        print(f"  {status}: {len(tally.get(status, []))}")
    print(f"{len(tally.get('agree', []))} passed, {len(tally.get('disagree', []))} failed")
    return 1 if tally.get("disagree") else 0


if __name__ == "__main__":
    sys.exit(main())
