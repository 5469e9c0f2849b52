#!/usr/bin/env bash
# The Python virtual environment of the URDF conformance check (conformance/run.sh) and of the
# example-robot-data half of the armlab-urdf import bench, and the coal comparison of
# armlab-collision (crates/armlab-collision/tests/suite/panda.rs): PyPI `pin` (Pinocchio), `coal`
# and `example-robot-data` in conformance/.venv (gitignored). Idempotent; quick when already there.
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=conformance/.venv
if "$VENV/bin/python" -c "import pinocchio, coal" 2>/dev/null &&
  ls -d "$VENV"/lib/python*/site-packages/cmeel.prefix/share/example-robot-data >/dev/null 2>&1; then
  exit 0
fi
# Nothing in `cargo test` needs this venv, so a failed install only warns here; conformance/run.sh
# then fails with its own message.
if ! { python3 -m venv "$VENV" &&
  "$VENV/bin/pip" install --quiet --disable-pip-version-check pin coal example-robot-data; }; then
  echo "warning: could not install pin, coal and example-robot-data into $VENV (URDF conformance unavailable)" >&2
fi
