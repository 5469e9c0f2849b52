#!/usr/bin/env bash
# armlab::traj: the independent peers its trajectory tests compare against
# (crates/armlab/tests/suite/traj_peers.rs runs crates/armlab/tests/peers/traj_peers.py):
# PyPI `numpy`, `scipy` (CubicSpline with clamped ends) and `roboticstoolbox-python` (jtraj,
# quintic, trapezoidal) in a venv at target/venv-traj/ (under target/ so git ignores it).
# Idempotent; quick when the venv already imports all three.
set -euo pipefail
cd "$(dirname "$0")/../.."
export DEBIAN_FRONTEND=noninteractive
VENV=target/venv-traj
CHECK="import numpy, scipy.interpolate, roboticstoolbox"
if [ -x "$VENV/bin/python" ] && "$VENV/bin/python" -c "$CHECK" >/dev/null 2>&1; then
  exit 0
fi
if ! python3 -m venv "$VENV" >/dev/null 2>&1; then
  # Debian's python3 needs python3-venv for ensurepip.
  apt-get update -qq >/dev/null && apt-get install -y -qq --no-install-recommends python3-venv >/dev/null
  python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --disable-pip-version-check numpy scipy roboticstoolbox-python
"$VENV/bin/python" -c "$CHECK"
