#!/bin/bash
# GPU session 24 (2026-12-21): every CUDA test of the suite (tests/ -k cuda; session 23's subset found solve_ppe calling the
# host solver's signature on the device backend), then the Poiseuille and Taylor-Green runs of gpu_session21.sh, in one call:
#   DEADLINE=570 bash benchmarks/gpu_session24.sh     (after the set-up calls of ../shared/device/README.md)
# The tracked tree (about 14 MiB) and .dev_b (49 MiB) together pass one call's 64 MiB carry, so this session split the set-up
# into three calls: `split -b 26000000 -d .dev_b/warp.tar.xz.part01 .dev_b/p01_` and move p01_00 into .dev_d (git-ignored);
# call 1 carries .dev_a and copies it to /root/stash, call 2 carries .dev_d and does the same, call 3 carries .dev_b and runs
#   cat /root/stash/warp.tar.xz.part00 /root/stash/p01_00 .dev_b/p01_01 | xz -d | tar -x -C /root/site
# followed by the README's pip line.
. "$(dirname "$0")/gpu_stage.sh"
stage 400 timeout 300 python3 -m pytest -q -p no:cacheprovider tests -k "cuda" 2>&1 | tail -n 25
SKIP_TESTS=1 DEADLINE=$(left) bash "$(dirname "$0")/gpu_session21.sh"
