#!/usr/bin/env bash
# GPU session 14 (2026-12-17): Hysing TC1 at dx = 1/160 for the two settings whose errors fell from 1/40 to 1/80 in all
# three metrics (docs/validation.md section 2.11): "compatible" divergence with alpha = 0, and the position form of the
# density-invariance term. Each is member 0 of benchmarks/tc1_ensemble.py (the plain case, with the net flux recorded);
# MEMBERS="0" by default, "0 1" adds the jittered member 1 (the round-off spread); a setting "tag:-" is the default case.
# Resumes from checkpoints while warm.
# Then, if time is left, the CUDA variants of the PPE tests of those two options.
# Usage (after the two set-up calls of ../shared/device/README.md): DEADLINE=520 bash benchmarks/gpu_session14.sh
. "$(dirname "$0")/gpu_stage.sh"
SETTINGS=${SETTINGS:-"ca0:solver.divergence=compatible,solver.density_relaxation=0 pos:solver.density_relaxation_form=position"}
for k in ${MEMBERS:-0}; do
  for s in $SETTINGS; do
    IFS=: read -r tag sets <<< "$s"
    set_args=""; [ "$sets" != "-" ] && for x in ${sets//,/ }; do set_args="$set_args --set $x"; done
    R="$W/ens160_$tag"
    [ -f "$R/m$k/done" ] && continue
    stage 60 python3 benchmarks/tc1_ensemble.py --dx 1/160 --first "$k" --members $((k + 1)) --device cuda --out "$R" $set_args
    mkdir -p "$OUT/ens160_$tag/m$k"
    cp "$R/m$k"/metrics.csv "$R/m$k"/resolved.toml "$R/m$k"/done "$OUT/ens160_$tag/m$k/" 2>/dev/null  # tc1_ensemble prints the member's errors
  done
done
if [ "${TESTS:-1}" = 1 ]; then
  stage 90 python3 -m pytest -q -p no:cacheprovider tests/test_ppe.py -k "compatible or position or relaxation" 2>&1 | tail -n 5
fi
echo "done after $(( $(date +%s) - start )) s"
