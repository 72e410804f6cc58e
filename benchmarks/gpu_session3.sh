#!/usr/bin/env bash
# GPU session 3 (2026-12-13): Hysing TC1 and Couette sweeps on CUDA into one folder each (the CPU
# points of the same grids are run on the CPU machine into the same folders; warpsph plot draws both),
# each stage only while the device time lasts (DEADLINE seconds from the start).
set -u
export PYTHONPATH=/root/site:$PWD:$PWD/.dev_c OPENBLAS_NUM_THREADS=1
DEADLINE=${DEADLINE:-300}
start=$(date +%s)
left() { echo $(( DEADLINE - ($(date +%s) - start) )); }
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > "$OUT/gpu.txt"
stage() {  # stage NEED_SECONDS command...
  local need=$1; shift
  if [ "$(left)" -gt "$need" ]; then timeout "$(left)" "$@"; echo "stage exit $? after $(( $(date +%s) - start )) s: $*"; else echo "skipped (time): $*"; fi
}
stage 30 python3 -m warpsph sweep cases/couette.toml --out "$OUT/sweep_couette" --grid dx=0.05,0.025,0.0125 --device cuda
stage 200 python3 -m warpsph sweep cases/bubble_hysing_tc1.toml --out "$OUT/sweep_tc1" --grid dx=1/160 --device cuda
stage 30 python3 -m warpsph sweep cases/bubble_hysing_tc1.toml --out "$OUT/sweep_tc1" --grid dx=1/40 --device cuda
stage 60 python3 -m warpsph sweep cases/bubble_hysing_tc1.toml --out "$OUT/sweep_tc1" --grid dx=1/80 --device cuda
find "$OUT" -name "*.npz" -path "*checkpoints*" -delete
cat "$OUT"/sweep_tc1/sweep.csv "$OUT"/sweep_couette/sweep.csv 2>/dev/null | cut -c1-200
