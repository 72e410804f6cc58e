#!/bin/bash
# GPU session 21 (2026-12-18): the session's new kernels on CUDA. (1) the CUDA variants of the fast tests that touch the
# per-step checks, the Poiseuille case and the two-phase step; (2) the Poiseuille start-up at 80 across on CUDA with the
# plain sum, solver.compensated and solver.laplacian_correction, against their CPU numbers (docs/validation.md section 9:
# L-inf / u_max at tau = 0.225 0.0386 / 0.0362 / 0.0083 %), metrics under $OUT/<tag>/.
# (3) the Taylor-Green vortex at half the step under both rate forms (session 22).
# Usage (after the set-up calls of ../shared/device/README.md): DEADLINE=540 bash benchmarks/gpu_session21.sh
# (SKIP_TESTS=1 leaves out (1), as gpu_session24.sh does after it ran every CUDA test)
. "$(dirname "$0")/gpu_stage.sh"
[ -n "${SKIP_TESTS:-}" ] || stage 300 timeout 240 python3 -m pytest -q -p no:cacheprovider tests/test_poiseuille.py tests/test_couette.py \
  tests/test_two_phase.py -k "cuda" 2>&1 | tail -n 8
for spec in plain:- comp:solver.compensated=true lap:solver.laplacian_correction=true; do
  tag=${spec%%:*}; set_=${spec#*:}
  args=(); [ "$set_" != "-" ] && args=(--set "$set_")
  stage 60 python3 -m warpsph run cases/poiseuille.toml --dx 1.25e-5 ${args[@]+"${args[@]}"} --device cuda --no-vtk --quiet \
    --out "$W/pois80_$tag"
  mkdir -p "$OUT/pois80_$tag" && cp "$W/pois80_$tag"/{metrics.csv,resolved.toml,run.log} "$OUT/pois80_$tag/" 2>/dev/null
  tail -n 1 "$W/pois80_$tag/metrics.csv" | awk -F, -v t="$tag" '{printf "%s: Linf/u_max %.4f %%\n", t, $4 / 2.5e-5 * 100}'
done
# (3, session 22) the rate form's share of u^n at r^n on CUDA: the Taylor-Green vortex at 50 across and half the default step
# (CPU: L1/U at t = 2 s 0.305 % under "rate", 2.277 % under "rate_at_predicted"; docs/validation.md section 8.1)
for m in rate rate_at_predicted; do
  stage 60 python3 -m warpsph run cases/taylor_green.toml --dx 0.02 --set seed=0 --set solver.dt_max=0.0025 \
    --set solver.reprojection=$m --device cuda --no-vtk --quiet --out "$W/tg50_half_$m"
  mkdir -p "$OUT/tg50_half_$m" && cp "$W/tg50_half_$m"/{metrics.csv,resolved.toml,run.log} "$OUT/tg50_half_$m/" 2>/dev/null
  tail -n 1 "$W/tg50_half_$m/metrics.csv" | awk -F, -v t="$m" '{printf "%s: L1/U %.3f %%\n", t, $3 / $5 * 100}'
done
