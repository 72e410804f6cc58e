#!/bin/bash
# GPU session 29 (2026-12-24): the CUDA tests of the whole suite (`tests -k cuda`; shifting.speed_floor's first CUDA run),
# then Hysing TC1 at dx = 1/160 from the lattice, each run read by benchmarks/circularity_smoothing.py (the bubble metric plus
# its circularity at 3h and 4h, so c_min also extrapolates to zero smoothing), one setting changed at a time from the case:
# which of them moves the zero-smoothing c_min, which sits 0.15-0.18 % below TP2D at 1/160 on the CPU (docs/validation.md
# section 2.20). PAR runs share the GPU at a time (their wall times are then not the code's speed).
#   TESTS=1 PAR=4 DEADLINE=560 bash benchmarks/gpu_session29.sh     (after the three set-up calls of gpu_session24.sh)
# VARIANTS: name:key=value,key=value ...  (name "base": the case as it is; member=K runs round-off member K, dx=D at D instead of DX). Each run's metrics.csv and log come back under
# $OUT/<name>; score them here with `python benchmarks/circularity_smoothing.py --score DIR ...`.
. "$(dirname "$0")/gpu_stage.sh"
PAR=${PAR:-4}
DX=${DX:-1/160}
T_END=${T_END:-2.1}
VARIANTS=${VARIANTS:-"base: dthalf:solver.cfl=0.125,solver.visc=0.0625,solver.force=0.125,solver.capillary=0.125 eps0.001:surface_tension.eps_normal=0.001 alpha0:solver.density_relaxation=0.0 curvif:surface_tension.curvature=\"interface\" tol1e-10:solver.ppe_tol=1e-10 fickian:shifting.form=\"fickian\" xuC0.02:shifting.coefficient=0.02 h1.3:solver.h_factor=1.3"}
if [ "${TESTS:-0}" = 1 ]; then
  stage 300 timeout 280 python3 -m pytest -q -p no:cacheprovider tests -k "cuda" 2>&1 | tail -n 15
fi
run_one() {  # name sets
  local name=$1 sets=$2 args=() x dx=$DX
  for x in ${sets//,/ }; do  # member=K: a round-off member; dx=D: this run's dx
    case $x in member=*) args+=(--member "${x#member=}") ;; dx=*) dx=${x#dx=} ;; *) args+=(--set "$x") ;; esac
  done
  [ -f "$W/$name/done" ] && return  # finished in an earlier call on this machine (its files came back then)
  mkdir -p "$OUT/$name"
  timeout "$(left)" python3 benchmarks/circularity_smoothing.py --dx "$dx" --t-end "$T_END" --device "${DEVICE:-cuda}" --out "$W/$name" \
    "${args[@]}" > "$OUT/$name/stdout.txt" 2>&1
  local rc=$?
  cp "$W/$name"/metrics.csv "$W/$name"/resolved.toml "$W/$name"/run.log "$W/$name"/done "$OUT/$name/" 2>/dev/null
  echo "$name rc $rc after $(( $(date +%s) - start )) s: $(cat "$W/$name/done" 2>/dev/null)"
}
n=0
for v in $VARIANTS; do
  name=${v%%:*}; sets=${v#*:}
  run_one "$name" "$sets" &
  n=$((n + 1)); [ $((n % PAR)) = 0 ] && wait
done
wait
echo "all done after $(( $(date +%s) - start )) s"
