#!/bin/bash
# GPU session 24, second call (2026-12-21): every CUDA test again after the day's review fixes (solver resets at checkpoints,
# the metrics' refresh, the phase-volume check, solve_ppe), then cuda_resume_check.py on CUDA and the host CPU.
#   DEADLINE=300 bash benchmarks/gpu_session24b.sh   (after the set-up calls; gpu_session24.sh says how they were split)
. "$(dirname "$0")/gpu_stage.sh"
stage 120 timeout 200 python3 -m pytest -q -p no:cacheprovider tests -k "cuda" 2>&1 | tail -n 15
stage 30 python3 benchmarks/cuda_resume_check.py --devices cuda:0,cpu 2>&1 | grep -v Warn
