#!/usr/bin/env bash
# Runs every test of armlab: installs what the tests need (scripts/setup.d/*.sh, each idempotent
# and quick when already done), then the whole workspace's tests, then the Python module's
# pytest suite (crates/armlab-py/tests, in the venv 70-python.sh makes).
set -euo pipefail
cd "$(dirname "$0")/.."
for s in scripts/setup.d/*.sh; do
  [ -e "$s" ] || continue
  echo "== setup: $s"
  bash "$s"
done
# The setup above made the peers' venvs: a test that compares with a peer fails, rather than
# skips, when its venv is missing.
export ARMLAB_REQUIRE_PEERS=1
cargo test --workspace --all-targets --no-fail-fast
cargo test --workspace --doc
# pytest exits 5 when it collects no test: that is a failure here too, as is any failing test.
crates/armlab-py/.venv/bin/python -m pytest -q -p no:cacheprovider crates/armlab-py/tests
