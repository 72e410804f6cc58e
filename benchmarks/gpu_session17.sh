#!/usr/bin/env bash
# GPU session 17 (2026-12-18): the CUDA variants of the tests no GPU has run since session 13 (TESTS=1), then round-off
# ensembles of Hysing TC1 (docs/validation.md sections 2.8, 2.14), each resumed from its checkpoints while the machine is warm.
# Usage (after the two set-up calls of ../shared/device/README.md):
#   TESTS=1 ENS="cc160:1/160:4:shifting.conserve_centroid=true def160:1/160:6:-" DEADLINE=540 bash benchmarks/gpu_session17.sh
# Session 19 adds DROP, session 20 TG (below). Each ENS entry is tag:dx:members:set[,set...] ("-" for none); members live in /root/runs/<tag>/m<k>, their metrics under $OUT/<tag>/.
. "$(dirname "$0")/gpu_stage.sh"
if [ "${TESTS:-0}" = 1 ]; then
  stage 300 timeout 240 python3 -m pytest -q -p no:cacheprovider tests/test_ppe.py tests/test_two_phase.py \
    -k "cuda and (compatible or position or relaxation or conserve_centroid or shifting)" 2>&1 | tail -n 8
fi
# RESUME="tag:folder:dx:set[,set...]" continues an archived `warpsph run` folder that holds a checkpoint, to the case's t_end,
# in $W/<tag> (metrics and log under $OUT/<tag>/). The quarter-step TC1 1/160 run made to t = 1 s on the CPU (docs/validation.md 2.17):
#   RESUME="cap160:benchmarks/results/runs_2026-12-18c/cap160_to_t1:1/160:solver.capillary=0.0625" DEADLINE=540 bash benchmarks/gpu_session17.sh
# (that run's first second used the rate form of sessions 8-21; a resume since session 22 continues under the new "rate",
# which at 1/160 and this step follows it within 0.022 % in v_c to t = 0.9 s: docs/validation.md 2.17, 8.1)
for r in ${RESUME:-}; do
  IFS=: read -r tag src dx sets <<< "$r"
  [ -d "$W/$tag" ] || cp -r "$src" "$W/$tag"
  set_args=""; [ "$sets" != "-" ] && for s in ${sets//,/ }; do set_args="$set_args --set $s"; done
  stage 60 python3 -m warpsph run cases/bubble_hysing_tc1.toml --dx "$dx" --device cuda --out "$W/$tag" --no-vtk --quiet --resume \
    $set_args 2>&1 | tail -n 3
  mkdir -p "$OUT/$tag" && cp "$W/$tag"/metrics.csv "$W/$tag"/run.log "$OUT/$tag/" 2>/dev/null
done
for e in ${ENS:-}; do
  IFS=: read -r tag dx n sets <<< "$e"
  set_args=""; [ "$sets" != "-" ] && for s in ${sets//,/ }; do set_args="$set_args --set $s"; done
  stage 100 python3 benchmarks/tc1_ensemble.py --dx "$dx" --members "$n" --out "$W/$tag" --device cuda \
    --deadline $(( $(left) - 150 )) $set_args 2>&1 | tail -n 8
  for m in "$W/$tag"/m*; do
    mkdir -p "$OUT/$tag/$(basename "$m")"
    cp "$m"/metrics.csv "$m"/done "$m"/run.log "$OUT/$tag/$(basename "$m")/" 2>/dev/null
  done
done
# DROP="20,30,40": the oscillating drop (cases/oscillating_drop.toml, docs/validation.md section 7) at those R / dx on CUDA;
# run folders in $W/drop, metrics, logs and the fit table under $OUT/drop/.
if [ -n "${DROP:-}" ]; then
  stage 60 python3 benchmarks/oscillating_drop.py --per-radius "$DROP" --device cuda --out "$W/drop" 2>&1 | grep -v Warn | tail -n 8
  for m in "$W"/drop/r*; do
    mkdir -p "$OUT/drop/$(basename "$m")"
    cp "$m"/metrics.csv "$m"/done "$m"/run.log "$m"/resolved.toml "$OUT/drop/$(basename "$m")/" 2>/dev/null
  done
  cp "$W"/drop/oscillating_drop.csv "$OUT/drop/" 2>/dev/null
fi
# TG="50,100,200": the Taylor-Green vortex (cases/taylor_green.toml, docs/validation.md section 8) at those particles across
# on CUDA; metrics, logs and the score table under $OUT/tg/.
if [ -n "${TG:-}" ]; then
  stage 60 python3 benchmarks/taylor_green.py --across "$TG" --device cuda --out "$W/tg" 2>&1 | grep -v Warn | tail -n 8
  for m in "$W"/tg/n*; do
    mkdir -p "$OUT/tg/$(basename "$m")"
    cp "$m"/metrics.csv "$m"/done "$m"/run.log "$OUT/tg/$(basename "$m")/" 2>/dev/null
  done
  cp "$W"/tg/taylor_green.csv "$OUT/tg/" 2>/dev/null
fi
echo "done after $(( $(date +%s) - start )) s"
