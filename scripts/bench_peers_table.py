"""The table of scripts/bench-peers.sh: armlab and its peers on the peer-bench kit's protocol.

Reads RESULTS/round*/ (armlab.json from `armlab bench --json`, the peers' own outputs) and prints
one markdown table of medians over the rounds, with each peer's time as a ratio of armlab's.
Usage: bench_peers_table.py RESULTS
"""
import glob
import json
import os
import re
import statistics
import sys

res_dir = sys.argv[1]
rounds = sorted(glob.glob(os.path.join(res_dir, "round*")))


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def load_json(path):
    try:
        with open(path) as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def parse_txt(path):
    """The C++ and Rust peers print `name runs=[..] median=X` and `ik NAME ... => rate= median= mean=`."""
    out = {}
    try:
        lines = open(path).read().splitlines()
    except OSError:
        return out
    for line in lines:
        m = re.match(r"^ik (\S+) .*=> rate=(\S+) median=(\S+) mean=(\S+)", line)
        if m:
            out["ik " + m[1]] = dict(rate=float(m[2]), median_us=float(m[3]), mean_us=float(m[4]))
            continue
        m = re.match(r"^(\S+).* runs=.* median=(\S+)", line)
        if m:
            out[m[1]] = float(m[2])
    return out


rows = {}  # key -> list over rounds of dicts


def add(key, **vals):
    rows.setdefault(key, []).append(vals)


for d in rounds:
    a = load_json(os.path.join(d, "armlab.json"))
    if a:
        add("fk armlab", ns=a["fk_ns"])
        add("fkj armlab", ns=a["fk_ns"] + a["jacobian_ns"])
        for s in a["solvers"]:
            add("ik armlab " + s["solver"], rate=s["verified_rate"], median_us=s["median_us"],
                mean_us=s["mean_us"], p95_us=s["p95_us"], p99_us=s["p99_us"],
                false=s["false_successes"])
    p = parse_txt(os.path.join(d, "pin_cpp_native.txt"))
    if p:
        add("fk Pinocchio C++ (-march=native)", ns=p.get("fk_ns"))
        add("fkj Pinocchio C++ (-march=native)", ns=p.get("computeFrameJacobian_LOCAL_ns"))
        for k, v in p.items():
            if k.startswith("ik "):
                add("ik Pinocchio C++ CLIK " + k[3:], rate=v["rate"], median_us=v["median_us"],
                    mean_us=v["mean_us"], note="own convergence test")
    k = parse_txt(os.path.join(d, "k_peer.txt"))
    if k:
        add("fk k 0.32 (end_transform)", ns=k.get("fk_end_transform_ns"))
        add("fkj k 0.32", ns=k.get("jacobian_ns"))
        for name, v in k.items():
            if name.startswith("ik "):
                add("ik k " + name[3:], rate=v["rate"], median_us=v["median_us"], mean_us=v["mean_us"],
                    note="own convergence test")
    t = load_json(os.path.join(d, "tracik.json"))
    if t:
        v = t["ik"]
        add("ik TRAC-IK (Speed, 5 ms)", rate=v["verified_rate"], median_us=v["median_us"],
            mean_us=v["mean_us"], p95_us=v["p95_us"])
    g = load_json(os.path.join(d, "ikgeo.json"))
    if g:
        add("cf ik-geo get_ik (all solutions)", rate=g.get("solve_rate"), median_us=g["get_ik"]["median_us"],
            mean_us=g["get_ik"]["mean_us"])
    rt = load_json(os.path.join(d, "rtb.json"))
    if rt:
        for name, v in rt.get("ik", {}).items():
            add("ik RTB " + name, rate=v["verified_rate"], median_us=v["median_us"], mean_us=v["mean_us"],
                p95_us=v["p95_us"])
    ip = load_json(os.path.join(d, "ikpy.json"))
    if ip and "ik" in ip and "median_us" in ip["ik"]:
        v = ip["ik"]
        add("ik ikpy", rate=v["verified_rate"], median_us=v["median_us"], mean_us=v["mean_us"],
            p95_us=v["p95_us"])


def m(key, field):
    return med([r.get(field) for r in rows.get(key, [])])


def fmt(x, spec):
    return "-" if x is None else format(x, spec)


def ratio(peer, ours):
    return "-" if peer is None or not ours else f"{peer / ours:.2f}x"


machine = open(os.path.join(res_dir, "machine.txt")).read().strip() if os.path.exists(
    os.path.join(res_dir, "machine.txt")) else ""
print(f"Peer-bench protocol, {len(rounds)} interleaved round(s), medians over the rounds.")
print("Ratios: the peer's time over armlab's (above 1: armlab is faster).")
print()
print("```text\n" + machine + "\n```\n")
print("| what | who | time | ratio | rate | mean | p95 | note |")
print("|---|---|---:|---:|---:|---:|---:|---|")
for kind, label in (("fk", "FK of link6"), ("fkj", "FK + Jacobian of link6")):
    ours = m(f"{kind} armlab", "ns")
    for key in sorted(rows, key=lambda s: (not s.endswith("armlab"), s)):
        if key.startswith(kind + " "):
            who = key[len(kind) + 1:]
            ns = m(key, "ns")
            print(f"| {label} | {who} | {fmt(ns, '.1f')} ns | {ratio(ns, ours) if who != 'armlab' else ''} | | | | |")
ours_ik = m("ik armlab bfgs", "median_us")
ours_cf = m("ik armlab analytic", "median_us")
for key in sorted(rows, key=lambda s: (not s.startswith("ik armlab"), not s.startswith("ik"), s)):
    if not (key.startswith("ik ") or key.startswith("cf ")):
        continue
    who = key[3:]
    base = ours_cf if key.startswith("cf ") else ours_ik
    mu = m(key, "median_us")
    rate = m(key, "rate")
    note = (rows[key][0].get("note") or "")
    false = m(key, "false")
    if false is not None:
        note = f"false successes {false:g}"
    r = "" if who.startswith("armlab") else ratio(mu, base)
    print(f"| IK from q = 0 | {who} | {fmt(mu, '.2f')} us | {r} | {fmt(None if rate is None else 100 * rate, '.2f')} % "
          f"| {fmt(m(key, 'mean_us'), '.2f')} us | {fmt(m(key, 'p95_us'), '.2f')} us | {note} |")
print()
print("IK ratios are against armlab's BFGS median; ik-geo's against armlab's closed form (analytic).")
print("Rates: the solver says success and FK of its answer is within 1e-4 m / 1e-4 rad inside the limits,")
print("except where the note says the peer's own convergence test is counted.")
print("FK timing: armlab's is the median of 200 batches of 1,000 calls, the C++ and Rust peers' the")
print("median of REPS whole loops of 1e6 calls; on a loaded machine the peers' loops also count the")
print("time their process was descheduled, so compare FK ratios from a quiet machine only.")
