#!/bin/bash
# GPU session 24 (2026-12-21): every CUDA test of the suite (tests/ -k cuda; session 23's subset found solve_ppe calling the
# host solver's signature on the device backend), then the Poiseuille and Taylor-Green runs of gpu_session21.sh, in one call:
#   DEADLINE=570 bash benchmarks/gpu_session24.sh     (after the set-up calls of ../shared/device/README.md)
. "$(dirname "$0")/gpu_stage.sh"
stage 400 timeout 300 python3 -m pytest -q -p no:cacheprovider tests -k "cuda" 2>&1 | tail -n 25
SKIP_TESTS=1 DEADLINE=$(left) bash "$(dirname "$0")/gpu_session21.sh"
