#!/usr/bin/env bash
# PySPH's dam break (examples/dam_break_2d.py, Koshizuka & Oka's scene: a column 1 x 2 in a 4 x 3 tank) side by side with
# warpsph's cases/dam_break.toml at the same L/dx, on this machine, one core each in turn:
#
#   bash benchmarks/pysph_dam_break.sh [L/dx]        (default 25)
#
# PySPH goes into its own venv (benchmarks/.pysph-venv, git-ignored) from PyPI, pinned; its run folder and warpsph's go to
# out/pysph/. benchmarks/pysph_front.py reads both outputs, scores the fronts against the data (T = 1, 2, 3) and prints
# one row per code and scheme: the wall time and the front's errors. PySPH runs to t = 0.7 s (T = 3.1) in its 4 x 4 tank,
# the same as warpsph's 4L x 3L up to the impact on the far wall. The wall time compared is each code's time loop: PySPH's
# "Run took" (its set-up, which compiles its generated code, left out) and warpsph's "done: ... in".
set -euo pipefail
cd "$(dirname "$0")/.."
RES=${1:-25}
VENV=benchmarks/.pysph-venv
OUT=out/pysph
mkdir -p "$OUT"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
if [ ! -x "$VENV/bin/pysph" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q "pysph==1.0b2" "matplotlib>=3.7,<4" "h5py>=3.8,<4"
fi
# PySPH's example: L = 1 m, dx = 1 / (L/dx); T = 3 is t = 0.677 s. Its default scheme (WCSPH) and its implicit
# incompressible one (IISPH, a pressure Poisson equation solved by relaxed Jacobi; its step is 10x WCSPH's)
for scheme in wcsph:100 iisph:10; do
  name=${scheme%%:*}; pfreq=${scheme#*:}
  start=$(date +%s.%N)
  timeout "${PYSPH_LIMIT:-600}" "$VENV/bin/pysph" run dam_break_2d --scheme "$name" --dx "$(python3 -c "print(1.0 / $RES)")" \
    --tf 0.7 --pfreq "$pfreq" -d "$OUT/pysph_${name}_$RES" > "$OUT/pysph_${name}_$RES.log" 2>&1 \
    || echo "PySPH $name stopped before t = 0.7 s (exit $?): $OUT/pysph_${name}_$RES.log"
  python3 -c "import time; print(time.time() - $start)" > "$OUT/pysph_${name}_$RES.time"
  # the front (t, the fluid's largest x) of every output PySPH wrote, also when it stopped early
  "$VENV/bin/python" - "$OUT/pysph_${name}_$RES" <<'PY'
import glob, sys
import h5py, numpy as np
rows = []
for f in sorted(glob.glob(sys.argv[1] + "/dam_break_2d_*.hdf5")):
    with h5py.File(f) as h:
        rows.append((float(h["solver_data"].attrs["t"]), float(np.max(h["particles/fluid/arrays/x"][:])),
                     int(h["solver_data"].attrs["count"])))
np.savetxt(sys.argv[1] + "/front.csv", np.array(rows), delimiter=",", header="t,x_max,step", comments="")
PY
done
.venv/bin/warpsph run cases/dam_break.toml --out "$OUT/warpsph_$RES" --overwrite --quiet --no-vtk \
  --set dx=$(python3 -c "print(0.146 / $RES)") --set t_end=0.2587941
.venv/bin/python benchmarks/pysph_front.py "$OUT" "$RES"
