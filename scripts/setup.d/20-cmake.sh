#!/usr/bin/env bash
# cmake: the `ik-geo` crate, measured side by side with armlab's closed-form IK in
# crates/armlab/benches/analytic.rs, depends on `nlopt`, whose build script compiles the NLopt C
# library with cmake. Idempotent: does nothing when cmake is already on PATH.
set -euo pipefail
if command -v cmake >/dev/null 2>&1; then
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq >/dev/null
apt-get install -y -qq --no-install-recommends cmake >/dev/null
command -v cmake >/dev/null
