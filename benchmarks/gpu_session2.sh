#!/usr/bin/env bash
# Device-resident PPE (AMG-PCG on the GPU): per-phase timings over N, then Hysing TC1 runs on CUDA.
set -u
export PYTHONPATH=/root/site:$PWD OPENBLAS_NUM_THREADS=1
mkdir -p "$OUT" /root/runs
python3 benchmarks/bench_step.py --devices cuda:0 --sizes 20000,80000,320000,1000000 --steps 10 --set solver.ppe_tol=1e-6 --csv "$OUT/bench_gpu_device_ppe.csv" 2>&1 | grep -v "^Warp\|^   " | tee "$OUT/bench_gpu_device_ppe.log"
for dx in 1/40 1/80; do
  tag=$(echo $dx | tr / _)
  python3 -m warpsph run cases/bubble_hysing_tc1.toml --dx $dx --device cuda --out /root/runs/tc1_$tag --overwrite --no-vtk --quiet
  cp -r /root/runs/tc1_$tag "$OUT/" ; rm -rf "$OUT/tc1_$tag/checkpoints"
done
