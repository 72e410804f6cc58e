#!/bin/bash
# Written in session 29 (2026-12-24), not yet run: no GPU machine could be started that session. For the next lease:
# the CUDA tests of the whole suite (`tests -k cuda`: surface_tension.fringe's and shifting.speed_floor's first CUDA
# runs), then Hysing TC1 from the lattice through benchmarks/circularity_smoothing.py (the bubble metric plus its
# circularity at 3h and 4h, so c_min also extrapolates to zero smoothing; docs/validation.md section 2.20), with
# surface_tension.fringe = "extend" for Xu's and the Fickian shift at 1/80 and 1/160, two round-off members each, to t = 3 s:
# the runs that decide whether "extend" becomes the default. PAR runs share the GPU at a time (their wall times are then
# not the code's speed).
#   TESTS=1 PAR=4 DEADLINE=560 bash benchmarks/gpu_session29.sh     (after the set-up calls of gpu_session24.sh; in session
#   29 the tree had grown to 19 MiB, so .dev_a needed splitting too: four set-up calls of about 25 MiB each)
# VARIANTS: name:key=value,key=value ...  (member=K runs round-off member K, dx=D at D instead of DX). Each run's
# metrics.csv and log come back under $OUT/<name>; score them here with `python benchmarks/circularity_smoothing.py --score
# DIR ...` and `python benchmarks/tc1_ensemble.py --score DIR ...`.
. "$(dirname "$0")/gpu_stage.sh"
PAR=${PAR:-4}
DX=${DX:-1/160}
T_END=${T_END:-3}
EXT='surface_tension.fringe="extend"' FICK='shifting.form="fickian"'
VARIANTS=${VARIANTS:-"xu160:$EXT fick160:$EXT,$FICK xu160m1:$EXT,member=1 fick160m1:$EXT,$FICK,member=1 xu80:$EXT,dx=1/80 fick80:$EXT,$FICK,dx=1/80 xu80m1:$EXT,dx=1/80,member=1 fick80m1:$EXT,$FICK,dx=1/80,member=1"}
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
