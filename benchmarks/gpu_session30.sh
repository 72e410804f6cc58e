#!/bin/bash
# GPU session 30 (2026-12-24): the runs gpu_session29.sh was written for (it could not run in session 29), plus Hysing TC2 at
# 1/80 with surface_tension.fringe = "extend" (the default-decision's other missing row). Set-up: this session packed the
# wheels in three ~34 MB pieces (.dev_a, .dev_d, .dev_b; .dev_b also holds pyamg's and tomli-w's wheels) because the tree is
# ~18 MiB; calls 1-2 copy .dev_a and .dev_d to /root/stash, call 3 unpacks and installs. Then, on the warm machine:
#   PAR=4 DEADLINE=570 VARIANTS="<the four 1/160 runs>" bash benchmarks/gpu_session29.sh       (one call)
#   TESTS=1 TC2=1 PAR=4 DEADLINE=570 bash benchmarks/gpu_session30.sh                           (the next call)
# The second call runs the CUDA tests, then TC2 at 1/80 beside gpu_session29.sh's remaining runs (those without a done
# file in /root/runs: the 1/80 ones). Runs that share the GPU give wall times that are not the code's speed.
. "$(dirname "$0")/gpu_stage.sh"
if [ "${TESTS:-0}" = 1 ]; then
  stage 300 timeout 200 python3 -m pytest -q -p no:cacheprovider tests -k "cuda" 2>&1 | tail -n 15
fi
if [ "${TC2:-0}" = 1 ]; then
  (mkdir -p "$OUT/tc2_80_ext"
   timeout "$(left)" python3 -m warpsph run cases/bubble_hysing_tc2.toml --dx 1/80 --device cuda --no-vtk --quiet \
     --out "$W/tc2_80_ext" --set 'surface_tension.fringe="extend"' > "$OUT/tc2_80_ext/stdout.txt" 2>&1
   echo "tc2_80_ext rc $? after $(( $(date +%s) - start )) s"
   cp "$W/tc2_80_ext"/metrics.csv "$W/tc2_80_ext"/resolved.toml "$W/tc2_80_ext"/run.log "$W/tc2_80_ext"/summary.* "$OUT/tc2_80_ext/" 2>/dev/null) &
fi
TESTS=0 DEADLINE=$(left) bash "$(dirname "$0")/gpu_session29.sh"
wait
echo "session 30 script done after $(( $(date +%s) - start )) s"
