#!/usr/bin/env bash
# Fuzz smoke for CI: every fuzz target's check (fuzz/src/lib.rs) replays the target's seeds
# (fuzz/seeds*/) and the committed minimised corpus of its 10-minute libFuzzer run
# (fuzz/corpus-min/TARGET/), then runs FUZZ_SMOKE_SECONDS (default 15) of deterministic
# mutations (truncations, bit flips, splices) of them. It is compiled as an ordinary test
# (`fuzz/tests/replay.rs`, `--no-default-features`: no libFuzzer, no nightly flags) into the
# main workspace's target/ so that it reuses the dependencies the tests built; building the
# cargo-fuzz binaries in CI would cost far more than the smoke (docs/fuzz.md).
set -euo pipefail
echo "== fuzz smoke (scripts/fuzz-smoke.sh)"
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root/fuzz"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"
export FUZZ_SMOKE_SECONDS="${FUZZ_SMOKE_SECONDS:-15}"
cargo test --no-default-features --test replay -- --nocapture
