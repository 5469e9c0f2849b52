"""Pinocchio's answers for the dynamics cases of dynamics_pinocchio.rs (PyPI `pin`).

Reads a JSON list of cases on stdin, one per URDF: {"urdf", "joints" (armlab's configuration
order), "mimic" ({joint: [followed, multiplier, offset]}), "gravity", "bodies" (armlab's body
order), "samples": [{"values" ({joint: value}, mimic joints included), "qd", "qdd", "tau",
"fext" (one [Tx Ty Tz Fx Fy Fz] row per body, base frame, moment about the base origin)}]}.
Writes, per case and sample, rnea, crba, the velocity product, the gravity torque, forward
dynamics, the centre of mass and its Jacobian, all in armlab's joint order.

Conventions bridged (from Pinocchio's documentation):
- Pinocchio builds a mimic joint as an ordinary joint; armlab's joint values are the reduced
  ones, G maps them to Pinocchio's (qd_pin = G qd, the mimic rows `multiplier`), and torques
  and the mass matrix reduce as G^T tau and G^T M G. Forward dynamics with mimic joints solves
  G^T M G qdd = tau - G^T nle (Pinocchio's aba otherwise).
- A continuous joint has nq = 2 (cos, sin) in Pinocchio.
- pin.Force is (linear, angular); an external force acts on a joint, in its LOCAL frame: a
  base-frame wrench about the base origin is oMi.actInv of it. Wrenches on bodies welded to the
  universe move nothing.
- crba fills the upper triangle only.
- centerOfMass sums the joints' subtrees and leaves out model.inertias[0] (the universe: links
  welded to it, and the URDF root link's inertial). armlab counts the welded links but has no
  root link inertial (the root becomes the base, which has no mass), so the reference adds
  inertias[0] minus the root link's <inertial> read from the URDF.
"""

import json
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin


def root_inertial(path):
    """(mass, centre of mass) of the URDF root link's <inertial> (zero when it has none)."""
    root = ET.parse(path).getroot()
    children = {j.find("child").get("link") for j in root.findall("joint")}
    link = next(lk for lk in root.findall("link") if lk.get("name") not in children)
    i = link.find("inertial")
    if i is None:
        return 0.0, np.zeros(3)
    m = float(i.find("mass").get("value"))
    o = i.find("origin")
    c = np.array([float(v) for v in o.get("xyz", "0 0 0").split()]) if o is not None else np.zeros(3)
    return m, c


def case(c):
    model = pin.buildModelFromUrdf(c["urdf"])
    model.gravity.linear = np.array(c["gravity"])
    data = model.createData()
    jid = {model.names[j]: j for j in range(1, model.njoints)}
    joints, mimic = c["joints"], c["mimic"]
    n = len(joints)
    G = np.zeros((model.nv, n))
    col = {name: k for k, name in enumerate(joints)}
    for name, j in jid.items():
        iv = model.joints[j].idx_v
        if name in mimic:
            target, mult, _ = mimic[name]
            G[iv, col[target]] = mult
        else:
            G[iv, col[name]] = 1.0
    mr, cr = root_inertial(c["urdf"])
    I0 = model.inertias[0]
    out = []
    for s in c["samples"]:
        q = pin.neutral(model)
        for name, j in jid.items():
            jm, v = model.joints[j], s["values"][name]
            if jm.nq == 1:
                q[jm.idx_q] = v
            else:
                q[jm.idx_q], q[jm.idx_q + 1] = np.cos(v), np.sin(v)
        qd, qdd, tau = (np.array(s[k]) for k in ("qd", "qdd", "tau"))
        vp, ap = G @ qd, G @ qdd
        pin.forwardKinematics(model, data, q)
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        for body, row in zip(c["bodies"], s["fext"]):
            if not any(row):
                continue
            j = model.frames[model.getFrameId(body, pin.FrameType.BODY)].parentJoint
            if j == 0:
                continue
            fext[j] = fext[j] + data.oMi[j].actInv(pin.Force(np.array(row[3:]), np.array(row[:3])))
        r = {}
        r["rnea"] = G.T @ pin.rnea(model, data, q, vp, ap, fext)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        r["crba"] = (G.T @ M @ G).tolist()
        r["gravity"] = G.T @ pin.computeGeneralizedGravity(model, data, q)
        g = model.gravity.linear.copy()
        model.gravity.linear = np.zeros(3)
        r["velocity_product"] = G.T @ pin.rnea(model, data, q, vp, np.zeros(model.nv))
        model.gravity.linear = g
        if mimic:
            nle = pin.rnea(model, data, q, vp, np.zeros(model.nv), fext)
            r["aba"] = np.linalg.solve(G.T @ M @ G, tau - G.T @ nle)
        else:
            r["aba"] = pin.aba(model, data, q, vp, tau, fext)
        com = pin.centerOfMass(model, data, q)
        Jc = pin.jacobianCenterOfMass(model, data, q)
        mp = data.mass[0]
        total = mp + I0.mass - mr
        r["com"] = (mp * com + I0.mass * I0.lever - mr * cr) / total
        r["com_jacobian"] = (mp / total * Jc @ G).tolist()
        out.append({k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items()})
    return {"pinocchio": pin.__version__, "samples": out}


json.dump([case(c) for c in json.load(sys.stdin)], sys.stdout)
