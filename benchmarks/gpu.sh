#!/usr/bin/env bash
# The GPU measurements, in named parts, on a machine set up as ../shared/device/README.md says (warp-lang, pyamg and
# tomli-w on PYTHONPATH; no pyvista there, so no VTK frames or pictures):
#
#   bash benchmarks/gpu.sh tests            # the CUDA tests (pytest -m cuda) and the device-parametrised PPE tests
#   bash benchmarks/gpu.sh sweeps           # the finest points of docs/validation.md's tables, side by side on the card
#   bash benchmarks/gpu.sh bench            # benchmarks/bench_step.py's table of ms per step (TC1 box, PPE to 1e-6)
#   bash benchmarks/gpu.sh freesurface      # the dam break at L/dx = 100 to T = 8 (its time to solution), and
#                                           # benchmarks/free_surface.py (water alone against water + air) on the card
#
# Parts may be combined (bash benchmarks/gpu.sh tests sweeps). Results go under $OUT (or out/gpu): logs and each sweep's
# sweep.csv as sweep_NAME.csv (docs/data/NAME/sweep.csv holds it); the sweeps' run folders stay in $WORK (default
# /tmp/warpsph-gpu), so a second call on the same machine resumes them. SWEEPS="tc1 rt" runs only those sweeps.
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-out/gpu}
WORK=${WORK:-/tmp/warpsph-gpu}
SWEEPS=${SWEEPS:-tc1 tc2 rt drop poiseuille dam_break}
mkdir -p "$OUT" "$WORK"
export OPENBLAS_NUM_THREADS=1 PYTHONUNBUFFERED=1
PY=${PYTHON:-python3}
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader > "$OUT/device.txt" 2>/dev/null || true
"$PY" -c "import warp as wp; wp.init(); print('warp', wp.__version__)" >> "$OUT/device.txt" 2>&1

sweep() {  # sweep NAME CASE GRID...: one CUDA sweep in the background (if NAME is in $SWEEPS), its log in $OUT
  local name=$1 case=$2
  shift 2
  [[ " $SWEEPS " == *" $name "* ]] || return 0
  "$PY" -m warpsph sweep "$case" --out "$WORK/sweep_$name" --device cuda "$@" > "$OUT/sweep_$name.log" 2>&1 &
}

for part in "$@"; do
  case $part in
    tests)
      "$PY" -m pytest -q -m "cuda or not slow" -p no:cacheprovider tests/test_cuda.py tests/test_ppe.py tests/test_neighbors.py \
        tests/test_kernels.py tests/test_couette.py tests/test_poiseuille.py 2>&1 | tee "$OUT/tests.log" | tail -3
      ;;
    sweeps)
      t0=$(date +%s)
      sweep tc1 cases/bubble_hysing_tc1.toml --grid dx=1/80,1/160
      sweep tc2 cases/bubble_hysing_tc2.toml --grid dx=1/80
      sweep rt cases/rayleigh_taylor.toml --grid dx=0.005
      sweep drop cases/oscillating_drop.toml --grid dx=0.2/20,0.2/25
      sweep poiseuille cases/poiseuille.toml --grid dx=1.25e-5
      sweep dam_break cases/dam_break.toml --grid dx=0.00146
      wait
      echo "sweeps: $(( $(date +%s) - t0 )) s side by side"
      for name in $SWEEPS; do
        cp "$WORK/sweep_$name/sweep.csv" "$OUT/sweep_$name.csv" && echo "== $name" && cut -d, -f1-12 "$OUT/sweep_$name.csv"
      done
      ;;
    bench)
      "$PY" benchmarks/bench_step.py --devices cuda:0 --sizes 50000,250000,1000000,4000000 --steps 8 \
        --set solver.ppe_tol=1e-6 --csv "$OUT/bench_step.csv" 2>&1 | tee "$OUT/bench.log" | tail -5
      ;;
    freesurface)
      t0=$(date +%s)
      "$PY" -m warpsph run cases/dam_break.toml --out "$WORK/dam_break_T8" --overwrite --device cuda --set dx=0.00146 \
        --set t_end=0.6901176 --set output.every=0.0431324 --no-vtk > "$OUT/dam_break_T8.log" 2>&1
      rc=$?
      echo "dam break L/dx = 100 to T = 8: exit $rc, $(( $(date +%s) - t0 )) s with start-up; $(grep -h 'done:' "$OUT/dam_break_T8.log" | tail -1)"
      cp "$WORK/dam_break_T8/metrics.csv" "$OUT/dam_break_T8_metrics.csv" 2>/dev/null
      "$PY" benchmarks/free_surface.py --device cuda --work "$WORK/dam_break_models" --data "$OUT/dam_break_models" \
        --figure "$OUT/dam_break_models.png" 2>&1 | tee "$OUT/free_surface.log" | tail -4
      ;;
    *)
      echo "unknown part $part (tests, sweeps, bench, freesurface)" >&2
      exit 2
      ;;
  esac
done
