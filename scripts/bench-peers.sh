#!/usr/bin/env bash
# armlab beside its peers on the peer-bench kit's protocol (issue #14), in one run, one table.
#
# The kit (../shared/peer-bench, or $PEER_BENCH) holds the peers' benchmark programs and the protocol:
# the Mover6 with +-pi limits (mover6.urdf), 10,000 poses from q ~ U(+-pi) (gen_poses.py, fixed
# seed), IK from q = 0, success = the solver says success and FK of its answer is within 1e-4 m /
# 1e-4 rad of the target inside the limits, FK timed cycling through all 10,000 q.
#
# Everything this script builds or installs goes under target/peer-bench (gitignored): a copy of
# the kit, a Python venv with the kit's requirements.txt (Pinocchio, TRAC-IK, ik-geo, RTB, ikpy), the
# Pinocchio C++ programs (pin-cpp/build.sh) and the `k` peer (cargo). Nothing of the kit is
# committed to this repository. Not part of CI: it takes 10-20 minutes and downloads the peers.
#
# Usage: scripts/bench-peers.sh            (ROUNDS=3 interleaved rounds; the table shows medians)
#   PEERS="pin_cpp tracik ikgeo k rtb ikpy"   which peers (default: pin_cpp tracik ikgeo k)
#   ROUNDS=N REPS=M                            rounds of the whole suite; in-process repetitions
#   ARMS="ur5 panda"                           more arms (PyPI example-robot-data): armlab's numeric
#                                              IK beside TRAC-IK on the same protocol
#                                              (scripts/bench_arms.py); ARMS="" skips them
#   DYN_ARMS="ur5 panda xarm7"                 dynamics rows: armlab's inverse dynamics, mass matrix
#                                              and forward dynamics beside Pinocchio C++'s rnea,
#                                              crba and aba (scripts/peer-dyn); DYN_ARMS="" skips
# Prints the table (markdown) on stdout and keeps every raw output in target/peer-bench/results/.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
KIT=${PEER_BENCH:-$ROOT/../shared/peer-bench}
WORK=$ROOT/target/peer-bench
VENV=$WORK/venv
ROUNDS=${ROUNDS:-3}
REPS=${REPS:-3}
PEERS=${PEERS:-"pin_cpp tracik ikgeo k"}
ARMS=${ARMS-"ur5 panda"}
DYN_ARMS=${DYN_ARMS-"ur5 panda xarm7"}
[ -f "$KIT/gen_poses.py" ] || { echo "bench-peers: no peer-bench kit at $KIT (set PEER_BENCH)" >&2; exit 1; }
has() { case " $PEERS " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
log() { echo "== $*" >&2; }

mkdir -p "$WORK"
if [ ! -f "$WORK/kit/gen_poses.py" ]; then
  log "copying the kit into $WORK/kit"
  rm -rf "$WORK/kit" && cp -r "$KIT" "$WORK/kit"
  rm -rf "$WORK/kit/results"
fi
cd "$WORK/kit"
if [ ! -x "$VENV/bin/python" ]; then
  log "venv with the kit's requirements.txt"
  python3 -m venv "$VENV"
fi
PY=$VENV/bin/python
if ! "$PY" -c "import numpy, pinocchio, pytracik, ik_geo" >/dev/null 2>&1; then
  "$PY" -m pip --disable-pip-version-check -q install -r requirements.txt >&2
fi
if [ -n "$ARMS$DYN_ARMS" ] && ! ls -d "$VENV"/lib/python*/site-packages/cmeel.prefix/share/example-robot-data >/dev/null 2>&1; then
  "$PY" -m pip --disable-pip-version-check -q install example-robot-data >&2
fi
[ -f poses.json ] || { log "poses.json (gen_poses.py)"; "$PY" gen_poses.py >&2; }
[ -f poses.txt ] || "$PY" poses_to_txt.py >&2
if has pin_cpp && [ ! -x pin-cpp/pin_bench_native ]; then
  log "Pinocchio C++ (pin-cpp/build.sh, about 2 minutes)"
  PY=$PY ./pin-cpp/build.sh >&2
fi
if has k && [ ! -x k-peer/target/release/k-peer ]; then
  log "the k peer (cargo)"
  # The copy lies inside this repository's folder: keep it out of armlab's cargo workspace.
  grep -q '^\[workspace\]' k-peer/Cargo.toml || printf '\n[workspace]\n' >>k-peer/Cargo.toml
  (cd k-peer && cargo build --release -q >&2)
fi
# The dynamics arms: their example-robot-data URDFs, Pinocchio's models and states, the C++ bench.
declare -A DYN_URDF=([ur5]=ur_description/urdf/ur5_robot.urdf [panda]=panda_description/urdf/panda.urdf
  [xarm7]=xarm_description/urdf/xarm7.urdf [ur10]=ur_description/urdf/ur10_robot.urdf
  [z1]=z1_description/urdf/z1.urdf)
if [ -n "$DYN_ARMS" ]; then
  ERD=$(ls -d "$VENV"/lib/python*/site-packages/cmeel.prefix/share/example-robot-data/robots)
  specs=()
  for arm in $DYN_ARMS; do
    [ -n "${DYN_URDF[$arm]:-}" ] || { echo "bench-peers: no dynamics arm '$arm' (${!DYN_URDF[*]})" >&2; exit 1; }
    specs+=("$arm=$ERD/${DYN_URDF[$arm]}")
  done
  log "Pinocchio C++ dynamics bench and models (scripts/peer-dyn/build.sh)"
  PY=$PY OUT=$WORK/pin-dyn "$ROOT/scripts/peer-dyn/build.sh" "${specs[@]}" >&2
fi
log "armlab (release)"
(cd "$ROOT" && cargo build --release -q -p armlab-cli >&2)
ARMLAB=$ROOT/target/release/armlab

RES=$WORK/results
rm -rf "$RES" && mkdir -p "$RES"
{ lscpu | grep -E "Model name|^CPU\(s\)"; uname -srm; date -u; uptime; } >"$RES/machine.txt" 2>/dev/null || true
run() { # run OUT CMD...: one benchmark, stdout to OUT; a failure is reported and the rest goes on
  local out=$1; shift
  log "round $r: $(basename "$1") ${*:2}"
  "$@" >"$out" 2>"$out.err" || echo "bench-peers: FAILED: $*" >&2
}
for r in $(seq 1 "$ROUNDS"); do
  d=$RES/round$r && mkdir -p "$d"
  run "$d/armlab.json" "$ARMLAB" bench mover6.urdf --body link6 --poses poses.json --initial-guess zero --json
  has pin_cpp && run "$d/pin_cpp_native.txt" ./pin-cpp/pin_bench_native pin-cpp/mover6_model.txt poses.txt "$REPS"
  has k && run "$d/k_peer.txt" ./k-peer/target/release/k-peer mover6.urdf poses.json "$REPS"
  for arm in $DYN_ARMS; do
    run "$d/dyn_pin_$arm.txt" "$WORK/pin-dyn/pin_dyn_bench" "$WORK/pin-dyn/${arm}_model.txt" "$WORK/pin-dyn/${arm}_states.txt" "$REPS"
    run "$d/dyn_armlab_$arm.json" "$ARMLAB" dynamics "$ERD/${DYN_URDF[$arm]}" --gravity 0,0,-9.81 --time 200000 --json
  done
  for p in tracik:tracik_bench:10000 ikgeo:ikgeo_bench:10000 rtb:rtb_bench:10000 ikpy:ikpy_bench:1000; do
    IFS=: read -r name script n <<<"$p"
    has "$name" || continue
    run "$d/$name.log" "$PY" "$script.py" "$REPS" "$n"
    [ -f "results/$name.json" ] && mv "results/$name.json" "$d/$name.json"
  done
done
"$PY" "$ROOT/scripts/bench_peers_table.py" "$RES"
[ -z "$DYN_ARMS" ] || "$PY" "$ROOT/scripts/bench_dynamics_table.py" "$RES" $DYN_ARMS
for arm in $ARMS; do
  log "$arm: TRAC-IK and armlab, $ROUNDS interleaved rounds (scripts/bench_arms.py)"
  # KDL's complaint about a root link with an inertia goes to stdout; the script works around it.
  "$PY" "$ROOT/scripts/bench_arms.py" "$ARMLAB" "$RES/arms" "$arm" 10000 "$ROUNDS" | grep -v '^The root link'
done
