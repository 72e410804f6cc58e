#!/usr/bin/env bash
# GPU session 7 (2026-12-13): how much nuisance choices move Hysing TC1's y_c(3) at a fixed dx (the time step, the PPE
# tolerance, the shifting coefficient), to set the resolution of the convergence study (docs/validation.md section 2.5).
# Usage (after the two set-up calls of ../shared/device/README.md):
#   RUNS="tc1:1/160:cap0.125:solver.capillary=0.125 tc1:1/80:default:-" DEADLINE=560 bash benchmarks/gpu_session7.sh
# Each entry is case:dx:tag:set[,set...] ("-" for none); each run lives in /root/runs/<case>_<dx>_<tag> and resumes
# from its last checkpoint while the machine is warm; its metrics, log and resolved case are copied under $OUT.
. "$(dirname "$0")/gpu_stage.sh"
for r in $RUNS; do
  IFS=: read -r c dx tag sets <<< "$r"
  case $c in tc1) f=cases/bubble_hysing_tc1.toml;; tc2) f=cases/bubble_hysing_tc2.toml;; *) f=cases/$c.toml;; esac
  set_args=""; [ "$sets" != "-" ] && for s in ${sets//,/ }; do set_args="$set_args --set $s"; done
  name="${c}_$(echo "$dx" | tr '/' '-')_$tag"; R="$W/$name"
  [ -f "$R/done" ] && continue
  extra="--overwrite"; [ -n "$(ls "$R/checkpoints" 2>/dev/null)" ] && extra="--resume"
  stage 60 bash -c "python3 -m warpsph run $f --dx $dx --device cuda --out $R --no-vtk --quiet $set_args $extra && touch $R/done"
  mkdir -p "$OUT/$name"; cp "$R"/metrics.csv "$R"/run.log "$R"/resolved.toml "$OUT/$name/" 2>/dev/null
  tail -n 2 "$R/run.log" | cut -c1-200
done
echo "done after $(( $(date +%s) - start )) s"
