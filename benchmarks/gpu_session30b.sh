#!/bin/bash
# GPU session 30, late (2026-12-24): finish the Fickian-extend TC1 run at 1/160 that the CPU took to t = 2.2 s (its newest
# checkpoint is in benchmarks/results/runs_2026-12-24c/f160_ext; circularity_smoothing.py's run_member resumes from it, here on
# CUDA), beside two more 1/160 runs with fringe = "extend" (the Fickian member 1, Xu member 0), then the CUDA tests if time is
# left. After the three set-up calls of gpu_session30.sh's header:
#   DEADLINE=500 bash benchmarks/gpu_session30b.sh
. "$(dirname "$0")/gpu_stage.sh"
EXT='surface_tension.fringe="extend"' FICK='shifting.form="fickian"'
mkdir -p "$W/f160_ext" "$OUT/f160_ext" && cp -r benchmarks/results/runs_2026-12-24c/f160_ext/* "$W/f160_ext/"
(timeout "$(left)" python3 benchmarks/circularity_smoothing.py --dx 1/160 --t-end 3 --device cuda --out "$W/f160_ext" \
   --set "$EXT" --set "$FICK" > "$OUT/f160_ext/stdout.txt" 2>&1
 echo "f160_ext (resumed) rc $? after $(( $(date +%s) - start )) s: $(cat "$W/f160_ext/done" 2>/dev/null)"
 cp "$W/f160_ext"/metrics.csv "$W/f160_ext"/run.log "$W/f160_ext"/done "$OUT/f160_ext/" 2>/dev/null) &
TESTS=0 PAR=2 DEADLINE=$(left) VARIANTS="fick160m1:$EXT,$FICK,member=1 xu160:$EXT" bash "$(dirname "$0")/gpu_session29.sh"
wait
stage 90 timeout 200 python3 -m pytest -q -p no:cacheprovider tests -k "cuda" 2>&1 | tail -n 8
echo "session 30b done after $(( $(date +%s) - start )) s"
