#!/usr/bin/env bash
# armlab-py (the `armlab` Python module): a venv at crates/armlab-py/.venv (gitignored) with
# pytest, numpy, maturin, Pinocchio (PyPI `pin`), example-robot-data and SciPy (the trajectory
# tests' peer: CubicSpline, BSpline, Slerp, ...) for the pytest suite in
# crates/armlab-py/tests/, and the module itself built from this checkout with
# `pip install ./crates/armlab-py` (maturin, release profile, into the workspace's target/).
# Idempotent: the packages are installed only when missing (pip's cache serves the wheels that
# conformance/.venv already downloaded); the module is reinstalled every run so the tests never
# see a stale build (cargo rebuilds only what changed: seconds when nothing did).
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=crates/armlab-py/.venv
if ! [ -x "$VENV/bin/python" ]; then
  if ! python3 -m venv "$VENV" >/dev/null 2>&1; then
    # Debian's python3 needs python3-venv for ensurepip.
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null && apt-get install -y -qq python3-venv >/dev/null
    rm -rf "$VENV"
    python3 -m venv "$VENV"
  fi
fi
PIP=("$VENV/bin/python" -m pip --disable-pip-version-check -q)
if ! "$VENV/bin/python" -c "import pytest, numpy, pinocchio, maturin, scipy.interpolate" >/dev/null 2>&1 ||
  ! ls -d "$VENV"/lib/python*/site-packages/cmeel.prefix/share/example-robot-data >/dev/null 2>&1; then
  "${PIP[@]}" install "maturin>=1.9,<2" pytest numpy scipy pin example-robot-data
fi
# --no-build-isolation: use the venv's maturin (on PATH for the build backend) rather than
# download one per build.
export PATH="$PWD/$VENV/bin:$PATH"
# ARMLAB_PY_PROFILE=dev (set by .ci/run): build in the dev profile, whose settings are the test
# profile's (Cargo.toml), so `cargo test` reuses the build, instead of pyproject.toml's release
# profile. (Not `test`: maturin's `cargo rustc --profile test` builds a test harness.)
if [ -n "${ARMLAB_PY_PROFILE:-}" ]; then
  export MATURIN_PEP517_ARGS="--profile $ARMLAB_PY_PROFILE"
fi
"${PIP[@]}" install --no-build-isolation --no-deps --force-reinstall ./crates/armlab-py
"$VENV/bin/python" -c "import armlab"
