#!/usr/bin/env bash
# One GPU-machine call's worth of measurements (see shared/device/README.md for the set-up calls).
# Writes logs and CSVs under $OUT.
set -u
export PYTHONPATH=/root/site:$PWD OPENBLAS_NUM_THREADS=1
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv > "$OUT/gpu.txt" 2>&1
python3 benchmarks/cuda_vs_cpu.py cases/couette.toml --out "$OUT/couette40_cpu_cuda.json" 2>&1 | grep -v "^Warp\|^   " | tee "$OUT/couette40.log"
python3 benchmarks/bench_step.py --devices cuda:0,cpu --sizes 20000,80000 --steps 10 --csv "$OUT/bench_small.csv" 2>&1 | grep -v "^Warp\|^   " | tee "$OUT/bench_small.log"
python3 benchmarks/bench_step.py --devices cuda:0 --sizes 320000,1000000 --steps 5 --set solver.ppe_tol=1e-6 --csv "$OUT/bench_large.csv" 2>&1 | grep -v "^Warp\|^   " | tee "$OUT/bench_large.log"
