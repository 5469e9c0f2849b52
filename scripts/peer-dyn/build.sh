#!/usr/bin/env bash
# Builds pin_dyn_bench (Pinocchio's rnea, crba and aba per call) header-only with -O3 -march=native
# against the `pin` wheel's cmeel prefix, as the peer-bench kit's pin-cpp/build.sh builds its FK
# bench, and writes each arm's model (Pinocchio's own URDF parser, through the Python bindings)
# as a text archive, with a file of random states.
# Usage: PY=venv/bin/python OUT=dir scripts/peer-dyn/build.sh URDF_NAME=PATH...
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY=${PY:?set PY to a python with pin installed}
OUT=${OUT:?set OUT to the output folder}
mkdir -p "$OUT"
P=$($PY -c "import sysconfig,os;print(os.path.join(sysconfig.get_paths()['purelib'],'cmeel.prefix'))")
if [ ! -x "$OUT/pin_dyn_bench" ]; then
  DEFS="-DNDEBUG -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12"
  g++ -std=c++17 -O3 -march=native -Wno-stringop-overread $DEFS -I"$P/include" -I"$P/include/eigen3" \
    "$HERE/pin_dyn_bench.cpp" -o "$OUT/pin_dyn_bench" -L"$P/lib" -Wl,-rpath,"$P/lib" -lboost_serialization
fi
for arg in "$@"; do
  name=${arg%%=*} urdf=${arg#*=}
  $PY - "$urdf" "$OUT/$name" <<'PYEOF'
import sys
import numpy as np
import pinocchio as pin
urdf, out = sys.argv[1], sys.argv[2]
m = pin.buildModelFromUrdf(urdf)
m.saveToText(out + "_model.txt")
rng = np.random.default_rng(7)
with open(out + "_states.txt", "w") as f:
    for _ in range(1000):
        q = pin.randomConfiguration(m)
        v, a, t = (rng.uniform(-1, 1, m.nv) for _ in range(3))
        f.write(" ".join(f"{x:.17g}" for x in np.concatenate([q, v, a, t])) + "\n")
PYEOF
done
