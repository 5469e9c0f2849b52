"""The dynamics rows of scripts/bench-peers.sh: armlab's inverse dynamics, mass matrix and forward
dynamics (`armlab dynamics URDF --time N --json`) beside Pinocchio C++'s rnea, crba and aba
(scripts/peer-dyn/pin_dyn_bench), per arm, medians over the rounds, as a markdown table.

Usage: bench_dynamics_table.py RESULTS_DIR ARM...
"""

import glob
import json
import os
import re
import statistics
import sys

res, arms = sys.argv[1], sys.argv[2:]
rounds = sorted(glob.glob(os.path.join(res, "round*")))
print("\n| arm | armlab inverse dynamics | Pinocchio rnea | ratio | armlab mass matrix | Pinocchio crba "
      "| ratio | armlab forward dynamics | Pinocchio aba | ratio |")
print("|---|---|---|---|---|---|---|---|---|---|")
for arm in arms:
    a = {"inverse_dynamics_ns": [], "mass_matrix_ns": [], "forward_dynamics_ns": []}
    p = {"rnea": [], "crba": [], "aba": []}
    for d in rounds:
        try:
            with open(os.path.join(d, f"dyn_armlab_{arm}.json")) as f:
                j = json.load(f)
            for k in a:
                a[k].append(j[k])
            with open(os.path.join(d, f"dyn_pin_{arm}.txt")) as f:
                text = f.read()
            for k in p:
                p[k].append(float(re.search(rf"^{k}_ns .* median=([0-9.]+)", text, re.M).group(1)))
        except (OSError, ValueError, AttributeError, KeyError):
            continue
    if not all(a.values()) or not all(p.values()):
        print(f"| {arm} | (missing results) |||||||||")
        continue
    cells = []
    for ak, pk in (("inverse_dynamics_ns", "rnea"), ("mass_matrix_ns", "crba"), ("forward_dynamics_ns", "aba")):
        x, y = statistics.median(a[ak]), statistics.median(p[pk])
        cells += [f"{x:.0f} ns", f"{y:.0f} ns", f"**{y / x:.2f}x**"]
    print(f"| {arm} | " + " | ".join(cells) + " |")
