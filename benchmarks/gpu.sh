#!/usr/bin/env bash
# The GPU measurements, in named parts, on a machine set up as ../shared/device/README.md says (warp-lang, pyamg and
# tomli-w on PYTHONPATH; no pyvista there, so no VTK frames or pictures):
#
#   bash benchmarks/gpu.sh tests            # the CUDA tests (pytest -m cuda) and the device-parametrised PPE tests
#   bash benchmarks/gpu.sh sweeps           # the finest points of docs/validation.md's tables, side by side on the card
#   bash benchmarks/gpu.sh bench            # benchmarks/bench_step.py's table of ms per step (TC1 box, PPE to 1e-6)
#   bash benchmarks/gpu.sh compile          # a first run's kernel compilation on a fresh cache, and after warpsph info --build
#   bash benchmarks/gpu.sh profile          # where TC1 1/160's time goes (benchmarks/time_to_solution.py), to t = 0.6
#   bash benchmarks/gpu.sh solution         # time to solution: TC1 1/160, RT dx = 0.005, TC2 1/80 (RUNS="tc1 rt tc2"), each
#                                           # alone on the card; CODE=DIR: the checkout at DIR (a baseline), run from there
#   bash benchmarks/gpu.sh memory           # bytes per particle on the card (benchmarks/memory.py); MEM_RUN=N: N for 100 steps
#   bash benchmarks/gpu.sh share            # eight TC1 points at 1/40 (a seed ensemble) sharing the card, against one at a time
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
        cp "$WORK/sweep_$name/sweep.csv" "$OUT/sweep_$name.csv" && echo "== $name" && cat "$OUT/sweep_$name.csv"
      done
      ;;
    bench)
      "$PY" benchmarks/bench_step.py --devices cuda:0 --sizes 50000,250000,1000000,4000000 --steps 8 \
        --set solver.ppe_tol=1e-6 --csv "$OUT/bench_step.csv" 2>&1 | tee "$OUT/bench.log" | tail -5
      ;;
    compile)
      first() {  # first LABEL: a short TC1 1/160 run; its wall time with start-up
        local t0=$(date +%s%N)
        "$PY" -m warpsph run cases/bubble_hysing_tc1.toml --out "$WORK/compile" --overwrite --device cuda --set dx=1/160 \
          --set t_end=0.005 --no-vtk --quiet
        echo "$1: $(( ($(date +%s%N) - t0) / 1000000 )) ms"
      }
      export WARP_CACHE_PATH="$WORK/cache_cold"
      rm -rf "$WARP_CACHE_PATH"
      first "first run, empty kernel cache" | tee "$OUT/compile.log"
      first "second run, cache filled" | tee -a "$OUT/compile.log"
      rm -rf "$WARP_CACHE_PATH"
      t0=$(date +%s%N)
      "$PY" -m warpsph info --build --device cuda 2>&1 | tail -4 | tee -a "$OUT/compile.log"
      echo "warpsph info --build, empty cache: $(( ($(date +%s%N) - t0) / 1000000 )) ms" | tee -a "$OUT/compile.log"
      first "first run after warpsph info --build" | tee -a "$OUT/compile.log"
      unset WARP_CACHE_PATH
      ;;
    profile)
      for patch in ${PATCHES:-none}; do  # PATCHES="none warpsph.ppe.system.REBUILD_EVERY=400": trials of fixed choices
        extra=()
        [[ $patch == none ]] || extra=(--patch "$patch")
        "$PY" benchmarks/time_to_solution.py cases/bubble_hysing_tc1.toml --device cuda --set dx=1/160 --set t_end=0.6 \
          ${PROFILE_SETS:-} "${extra[@]}" --label "$patch" --csv "$OUT/time_to_solution.csv" ${PLAIN:---no-plain} \
          > "$OUT/profile_${patch//[^A-Za-z0-9]/_}.log" 2>&1
        tail -30 "$OUT/profile_${patch//[^A-Za-z0-9]/_}.log" | grep -E "label|wall|_s:|launches|reads|done"
      done
      ;;
    solution)
      declare -A RUN_CASE=([tc1]="cases/bubble_hysing_tc1.toml --set dx=1/160" [rt]="cases/rayleigh_taylor.toml --set dx=0.005"
                           [tc2]="cases/bubble_hysing_tc2.toml --set dx=1/80")
      tag=${CODE:+base}
      for name in ${RUNS:-tc1 rt tc2}; do  # a short run first: the kernels compiled before the one timed
        (cd "${CODE:-.}" && "$PY" -m warpsph run ${RUN_CASE[$name]} --out "$WORK/warm_$name" --overwrite --device cuda \
          --set t_end=0.001 --no-vtk --quiet > /dev/null 2>&1)
      done
      for name in ${RUNS:-tc1 rt tc2}; do
        (cd "${CODE:-.}" && "$PY" -m warpsph run ${RUN_CASE[$name]} --out "$WORK/solution_$name${tag:+_$tag}" \
          --overwrite --device cuda --no-vtk --quiet > /dev/null 2>&1)
        echo "$name${tag:+ ($tag)}: $(grep -h 'done:' "$WORK/solution_$name${tag:+_$tag}/run.log" | tail -1 | sed 's/.*done: //')"
      done | tee -a "$OUT/solution.log"
      ;;
    memory)
      "$PY" benchmarks/memory.py --device cuda:0 --sizes ${MEM_SIZES:-250000,1000000,4000000} --run ${MEM_RUN:-0} \
        --csv "$OUT/memory.csv" 2>&1 | grep -v "does not divide" | tee "$OUT/memory.log"
      ;;
    share)
      for workers in ${SHARE_WORKERS:-1 default}; do
        extra=()
        [[ $workers == default ]] || extra=(--workers "$workers")
        rm -rf "$WORK/share_$workers"
        t0=$(date +%s%N)
        "$PY" -m warpsph sweep cases/bubble_hysing_tc1.toml --out "$WORK/share_$workers" --device cuda --set dx=1/40 \
          --set t_end=${SHARE_T_END:-1.0} --set jitter=0.001 --grid seed=1,2,3,4,5,6,7,8 "${extra[@]}" > "$OUT/share_$workers.log" 2>&1
        ms=$(( ($(date +%s%N) - t0) / 1000000 ))
        echo "8 points, workers $workers: $ms ms, $(( 8 * 3600000 / ms )) points per hour; $(grep -o '[0-9]* points, [0-9]* at a time' "$OUT/share_$workers.log")"
        cp "$WORK/share_$workers/sweep.csv" "$OUT/share_$workers.csv" 2>/dev/null
      done | tee "$OUT/share.log"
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
      echo "unknown part $part (tests, sweeps, bench, compile, profile, solution, memory, share, freesurface)" >&2
      exit 2
      ;;
  esac
done
