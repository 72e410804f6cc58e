#!/bin/bash
# GPU session 23 (2026-12-18): the CUDA variants of the fast tests touched this session (the wall corner condition, the
# hydrostatic split's body acceleration, metrics.compressive), and the session 21-22 kernels never yet run on CUDA. Fits one call after the first set-up call of ../shared/device/README.md:
#   DEADLINE=300 bash benchmarks/gpu_session23.sh
. "$(dirname "$0")/gpu_stage.sh"
stage 60 timeout 280 python3 -m pytest -q -p no:cacheprovider tests/test_step.py tests/test_two_phase.py tests/test_couette.py \
  tests/test_poiseuille.py tests/test_ppe.py -k "cuda" 2>&1 | tail -n 15
