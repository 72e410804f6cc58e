#!/usr/bin/env bash
# GPU session 16 (2026-12-18): the CUDA variants of the tests no GPU has run since session 13, then Hysing TC1 with
# shifting.conserve_centroid at 1/160 (docs/validation.md section 2.14), a 1/80 round-off ensemble of it, and the two
# 1/160 runs archived at t = 2 s (session 14, 15) finished from their checkpoints.
# Usage (after the two set-up calls of ../shared/device/README.md): DEADLINE=560 bash benchmarks/gpu_session16.sh
. "$(dirname "$0")/gpu_stage.sh"
stage 300 timeout 220 python3 -m pytest -q -p no:cacheprovider -x tests/test_ppe.py tests/test_two_phase.py \
  -k "cuda and (compatible or position or relaxation or conserve_centroid or shifting)" 2>&1 | tail -n 5
RUNS="tc1:1/160:cc:shifting.conserve_centroid=true" bash "$(dirname "$0")/gpu_session7.sh" 2>&1 | tail -n 3
stage 120 python3 benchmarks/tc1_ensemble.py --dx 1/80 --members 4 --out "$W/ens80_cc" --device cuda --deadline $(( $(left) - 60 )) \
  --set shifting.conserve_centroid=true 2>&1 | tail -n 8
mkdir -p "$OUT/ens80_cc"; for m in "$W"/ens80_cc/m*; do mkdir -p "$OUT/ens80_cc/$(basename "$m")"; cp "$m"/metrics.csv "$m"/done "$OUT/ens80_cc/$(basename "$m")/" 2>/dev/null; done
R="$W/resume_arith_pos"; [ -d "$R" ] || cp -r benchmarks/results/runs_2026-12-17d/arith_pos_160 "$R"
stage 90 python3 -m warpsph run cases/bubble_hysing_tc1.toml --dx 1/160 --device cuda --out "$R" --no-vtk --quiet --resume \
  --set solver.viscosity_mean=arithmetic --set solver.visc=0.378125 --set solver.density_relaxation_form=position
mkdir -p "$OUT/resume_arith_pos"; cp "$R"/metrics.csv "$R"/run.log "$OUT/resume_arith_pos/" 2>/dev/null
R="$W/resume_ca0"; [ -d "$R" ] || cp -r benchmarks/results/runs_2026-12-17c/ens160_ca0 "$R"
stage 90 python3 benchmarks/tc1_ensemble.py --dx 1/160 --members 1 --out "$R" --device cuda \
  --set solver.divergence=compatible --set solver.density_relaxation=0 2>&1 | tail -n 4
mkdir -p "$OUT/resume_ca0"; cp "$R"/m0/metrics.csv "$R"/m0/done "$OUT/resume_ca0/" 2>/dev/null
echo "done after $(( $(date +%s) - start )) s"
