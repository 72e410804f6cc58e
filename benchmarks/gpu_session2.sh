#!/usr/bin/env bash
# Device-resident PPE (AMG-PCG on the GPU): per-phase timings over N, then Hysing TC1 at dx = 1/160 on CUDA
# (resumable: call again with RESUME=1 to continue a run cut by the time limit).
set -u
export PYTHONPATH=/root/site:$PWD OPENBLAS_NUM_THREADS=1
mkdir -p "$OUT" /root/runs
if [ -z "${RESUME:-}" ]; then
  python3 benchmarks/bench_step.py --devices cuda:0 --sizes 20000,320000,1000000 --steps 5 --set solver.ppe_tol=1e-6 --csv "$OUT/bench_gpu_device_ppe.csv" 2>&1 | grep -v "^Warp\|^   " | tee "$OUT/bench_gpu_device_ppe.log"
  flag=--overwrite
else
  flag=--resume
fi
timeout ${RUN_LIMIT:-400} python3 -m warpsph run cases/bubble_hysing_tc1.toml --dx 1/160 --device cuda --out /root/runs/tc1_1_160 $flag --no-vtk --quiet
echo "run exit $?"
mkdir -p "$OUT/tc1_1_160"; cp /root/runs/tc1_1_160/{metrics.csv,resolved.toml,run.log} "$OUT/tc1_1_160/" 2>/dev/null
tail -2 /root/runs/tc1_1_160/run.log
