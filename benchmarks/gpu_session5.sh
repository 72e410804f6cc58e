#!/usr/bin/env bash
# GPU session 5 (2026-12-13 evening): the graph-captured ELL device PCG, checked and timed, then Hysing TC1 at
# dx = 1/320 with the defaults (resumable across calls: runs live in /root/runs while the machine is warm).
# Usage (after the two set-up calls of ../shared/device/README.md):
#   STAGES=pbt DEADLINE=560 bash benchmarks/gpu_session5.sh
# p: pytest (CUDA), b: step benchmark at 250k, B: at 50k and 1M, t: TC1 1/320 (resumes), g: 4M benchmark,
# c: TC1 1/160 with shifting.coefficient in $CVALS (default 0.06 0.08; docs/validation.md section 2.4; each resumes)
. "$(dirname "$0")/gpu_stage.sh"
STAGES=${STAGES:-t}
B="python3 benchmarks/bench_step.py --devices cuda:0 --steps 8 --set solver.ppe_tol=1e-6"
case "$STAGES" in *p*)
  stage 60 python3 -m pytest -q -x tests/test_ppe.py -k "device_solver" 2>&1 | tail -n 5 | tee "$OUT/pytest.log"
  grep -q " passed" "$OUT/pytest.log" && ! grep -q "failed" "$OUT/pytest.log" || touch "$W/no_graph";; esac
NG=""; [ -f "$W/no_graph" ] && NG="--set solver.ppe_graph=false" && echo "the device-solver test failed: TC1 runs without the graph"
case "$STAGES" in *b*)  # b: 250k with and without the graph (same process order as B)
  stage 60 bash -c "$B --sizes 250000 --csv $OUT/bench_graph_250k.csv 2>&1 | grep -v '^Warp\|^   ' | tee $OUT/bench_graph_250k.log"
  stage 60 bash -c "$B --sizes 250000 --set solver.ppe_graph=false --csv $OUT/bench_nograph_250k.csv 2>&1 | grep -v '^Warp\|^   ' | tee $OUT/bench_nograph_250k.log";; esac
case "$STAGES" in *B*)  # B: 50k and 1M with and without the graph
  stage 60 bash -c "$B --sizes 50000,1000000 --csv $OUT/bench_graph.csv 2>&1 | grep -v '^Warp\|^   ' | tee $OUT/bench_graph.log"
  stage 60 bash -c "$B --sizes 50000,1000000 --set solver.ppe_graph=false --csv $OUT/bench_nograph.csv 2>&1 | grep -v '^Warp\|^   ' | tee $OUT/bench_nograph.log";; esac
case "$STAGES" in *t*)
  R="$W/tc1_320"; extra="--overwrite"; [ -n "$(ls "$R/checkpoints" 2>/dev/null)" ] && extra="--resume"
  stage 60 python3 -m warpsph run cases/bubble_hysing_tc1.toml --dx 1/320 --device cuda --out "$R" --no-vtk --quiet $NG $extra
  pkill -f "warpsph run" 2>/dev/null; sleep 1
  mkdir -p "$OUT/tc1_320"; cp "$R"/metrics.csv "$R"/run.log "$R"/resolved.toml "$OUT/tc1_320/" 2>/dev/null
  tail -n 3 "$R/run.log" | cut -c1-200;; esac
case "$STAGES" in *g*)
  stage 90 bash -c "$B --sizes 4000000 --steps 5 --csv $OUT/bench_4m.csv 2>&1 | grep -v '^Warp\|^   ' | tee $OUT/bench_4m.log";; esac
case "$STAGES" in *c*)
  for C in ${CVALS:-0.06 0.08}; do
    R="$W/tc1_160_c$C"; extra="--overwrite"; [ -n "$(ls "$R/checkpoints" 2>/dev/null)" ] && extra="--resume"
    [ -f "$R/done" ] && continue
    stage 60 bash -c "python3 -m warpsph run cases/bubble_hysing_tc1.toml --dx 1/160 --device cuda --out $R --no-vtk --quiet $NG --set shifting.coefficient=$C $extra && touch $R/done"
    mkdir -p "$OUT/tc1_160_c$C"; cp "$R"/metrics.csv "$R"/run.log "$R"/resolved.toml "$OUT/tc1_160_c$C/" 2>/dev/null
    tail -n 2 "$R/run.log" | cut -c1-200
  done;; esac
echo "done after $(( $(date +%s) - start )) s"
