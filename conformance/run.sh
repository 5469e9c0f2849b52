#!/usr/bin/env bash
# Conformance of armlab's URDF import against Pinocchio on every URDF of example-robot-data.
# Makes conformance/.venv (gitignored) with PyPI `pin` and `example-robot-data`, builds the probe,
# compares every link's pose and Jacobian at random configurations to 1e-9, prints a line per
# robot (the reason for every refused one) and the tally. Exit status 1 if any imported robot
# disagrees. CONFORMANCE_SAMPLES sets the configurations per robot (default 10).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=conformance/.venv
if ! "$VENV/bin/python" -c "import pinocchio" 2>/dev/null || \
   [ -z "$(ls -d "$VENV"/lib/python*/site-packages/cmeel.prefix/share/example-robot-data 2>/dev/null)" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install --quiet --disable-pip-version-check pin example-robot-data
fi
cargo build --quiet --release -p armlab-urdf --example conformance_probe
exec "$VENV/bin/python" conformance/compare.py target/release/examples/conformance_probe
