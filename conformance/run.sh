#!/usr/bin/env bash
# Conformance of armlab's URDF import against Pinocchio on every URDF of example-robot-data.
# Makes conformance/.venv (gitignored; scripts/setup.d/30-urdf.sh) with PyPI `pin` and
# `example-robot-data`, builds the probe, compares every link's pose and Jacobian at random
# configurations to 1e-9, prints a line per robot (the reason for every refused one) and the
# tally. Exit status 1 if any robot that armlab imports disagrees.
# CONFORMANCE_SAMPLES sets the configurations per robot (default 10).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.d/30-urdf.sh
if ! conformance/.venv/bin/python -c "import pinocchio" 2>/dev/null; then
  echo "error: conformance/.venv has no Pinocchio (pip install pin example-robot-data failed)" >&2
  exit 1
fi
cargo build --quiet -p armlab-urdf --example conformance_probe
exec conformance/.venv/bin/python conformance/compare.py target/debug/examples/conformance_probe
