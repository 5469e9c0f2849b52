#!/usr/bin/env bash
# armlab-robot: python-can (its socketcand client checks armlab's socketcand framing) in a venv
# at .venv-robot/. Idempotent; quick when the venv already has python-can.
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=.venv-robot
if ! command -v python3 >/dev/null 2>&1; then
  echo "40-robot: python3 not found; the python-can socketcand test will be skipped" >&2
  exit 0
fi
if [ -x "$VENV/bin/python" ] && "$VENV/bin/python" -c "import can" >/dev/null 2>&1; then
  exit 0
fi
if ! python3 -m venv "$VENV" >/dev/null 2>&1; then
  # Debian's python3 needs python3-venv for ensurepip.
  apt-get update -qq >/dev/null && apt-get install -y -qq python3-venv >/dev/null
  python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --disable-pip-version-check "python-can>=4.3,<5"
