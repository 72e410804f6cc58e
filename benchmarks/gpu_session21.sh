#!/bin/bash
# GPU session 21 (2026-12-18): the session's new kernels on CUDA. (1) the CUDA variants of the fast tests that touch the
# per-step checks, the Poiseuille case and the two-phase step; (2) the Poiseuille start-up at 80 across on CUDA with the
# plain sum, solver.compensated and solver.laplacian_correction, against their CPU numbers (docs/validation.md section 9:
# L-inf / u_max at tau = 0.225 0.0386 / 0.0362 / 0.0083 %), metrics under $OUT/<tag>/.
# Usage (after the two set-up calls of ../shared/device/README.md): DEADLINE=540 bash benchmarks/gpu_session21.sh
. "$(dirname "$0")/gpu_stage.sh"
stage 300 timeout 240 python3 -m pytest -q -p no:cacheprovider tests/test_poiseuille.py tests/test_couette.py \
  tests/test_two_phase.py -k "cuda" 2>&1 | tail -n 8
for spec in plain:- comp:solver.compensated=true lap:solver.laplacian_correction=true; do
  tag=${spec%%:*}; set_=${spec#*:}
  args=(); [ "$set_" != "-" ] && args=(--set "$set_")
  stage 60 python3 -m warpsph run cases/poiseuille.toml --dx 1.25e-5 ${args[@]+"${args[@]}"} --device cuda --no-vtk --quiet \
    --out "$W/pois80_$tag"
  mkdir -p "$OUT/pois80_$tag" && cp "$W/pois80_$tag"/{metrics.csv,resolved.toml,run.log} "$OUT/pois80_$tag/" 2>/dev/null
  tail -n 1 "$W/pois80_$tag/metrics.csv" | awk -F, -v t="$tag" '{printf "%s: Linf/u_max %.4f %%\n", t, $4 / 2.5e-5 * 100}'
done
