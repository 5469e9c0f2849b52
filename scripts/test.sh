#!/usr/bin/env bash
# Runs every test of armlab: installs what the tests need (scripts/setup.d/*.sh, each idempotent
# and quick when already done), then the whole workspace's tests.
set -euo pipefail
cd "$(dirname "$0")/.."
for s in scripts/setup.d/*.sh; do
  [ -e "$s" ] || continue
  echo "== setup: $s"
  bash "$s"
done
cargo test --workspace --all-targets --no-fail-fast
cargo test --workspace --doc
