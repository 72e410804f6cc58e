#!/bin/bash
# GPU session 30 (2026-12-24, an H200): finish the Fickian-extend TC1 run at 1/160 that the CPU took to t = 2.2 s (its newest
# checkpoint is in benchmarks/results/runs_2026-12-24c/f160_ext; circularity_smoothing.py's run_member resumes from it, here on
# CUDA), beside two more 1/160 runs with fringe = "extend" (the Fickian member 1, Xu member 0), then the CUDA tests.
#   DEADLINE=470 bash benchmarks/gpu_session30b.sh               (the first call after the set-up)
#   MORE=1 DEADLINE=330 bash benchmarks/gpu_session30b.sh        (the next call: TC2 at 1/80, default and extend, beside
#                                                                 Xu member 1 at 1/160)
# Set-up (the tree is ~18 MiB, a call carries 64 MiB): the warp wheel from ../shared/device/pack-gpu-wheels.sh, re-split as
# `split -b 34000000 -d warp.tar.xz` into .dev_a (wc_00), .dev_d (wc_01) and .dev_b (wc_02, with pyamg's and tomli-w's wheels),
# all git-excluded. Call 1 carries .dev_a, call 2 .dev_d, each `cp .dev_X/* /root/stash/`; call 3 carries .dev_b and runs
#   mkdir -p /root/site && cat /root/stash/wc_00 /root/stash/wc_01 .dev_b/wc_02 | xz -d | tar -x -C /root/site &&
#   python3 -m pip install -q --no-index --no-deps --no-compile --target /root/site .dev_b/pyamg-*.whl .dev_b/tomli_w-*.whl
# followed by this script. A call brings back at most 8 files of $OUT; copy the rest in a later call from /root/runs.
# Runs that share the GPU give wall times that are not the code's speed.
. "$(dirname "$0")/gpu_stage.sh"
EXT='surface_tension.fringe="extend"' FICK='shifting.form="fickian"'
if [ "${MORE:-0}" = 1 ]; then
  for v in def ext; do
    sets=(); [ $v = ext ] && sets=(--set "$EXT")
    mkdir -p "$OUT/tc2_80_$v"
    (timeout "$(left)" python3 -m warpsph run cases/bubble_hysing_tc2.toml --dx 1/80 --device cuda --no-vtk --quiet \
       --out "$W/tc2_80_$v" "${sets[@]}" > "$OUT/tc2_80_$v/stdout.txt" 2>&1
     echo "tc2_80_$v rc $?"
     cp "$W/tc2_80_$v"/metrics.csv "$W/tc2_80_$v"/run.log "$OUT/tc2_80_$v/" 2>/dev/null) &
  done
  TESTS=0 PAR=1 DEADLINE=$(left) VARIANTS="xu160m1:$EXT,member=1" bash "$(dirname "$0")/gpu_session29.sh"
  wait
  exit 0
fi
mkdir -p "$W/f160_ext" "$OUT/f160_ext" && cp -r benchmarks/results/runs_2026-12-24c/f160_ext/* "$W/f160_ext/"
(timeout "$(left)" python3 benchmarks/circularity_smoothing.py --dx 1/160 --t-end 3 --device cuda --out "$W/f160_ext" \
   --set "$EXT" --set "$FICK" > "$OUT/f160_ext/stdout.txt" 2>&1
 echo "f160_ext (resumed) rc $? after $(( $(date +%s) - start )) s: $(cat "$W/f160_ext/done" 2>/dev/null)"
 cp "$W/f160_ext"/metrics.csv "$W/f160_ext"/run.log "$W/f160_ext"/done "$OUT/f160_ext/" 2>/dev/null) &
TESTS=0 PAR=2 DEADLINE=$(left) VARIANTS="fick160m1:$EXT,$FICK,member=1 xu160:$EXT" bash "$(dirname "$0")/gpu_session29.sh"
wait
stage 90 timeout 200 python3 -m pytest -q -p no:cacheprovider tests -k "cuda" 2>&1 | tail -n 8
echo "session 30b done after $(( $(date +%s) - start )) s"
