#!/bin/bash
# GPU session 31 (2026-12-24): the acceptance runs that the Fickian shift with surface_tension.fringe = "extend" still
# lacks (docs/validation.md section 2.20: TC1 meets every figure with it, but Rayleigh-Taylor and TC2 were run with Xu's
# shift only), side by side on one GPU, beside a probe of TC1's fixed-h/dx circularity deficit at h = 1.3 dx:
#   rt_005_f     Rayleigh-Taylor, dx = 0.005, shifting.form = "fickian" (no surface tension, so no fringe), VTK frames kept
#   tc2_80_fe    Hysing TC2, dx = 1/80, Fickian + extend
#   h13_80_fe    Hysing TC1, dx = 1/80, Fickian + extend, solver.h_factor = 1.3 (benchmarks/circularity_smoothing.py: the
#   h13_160_fe   bubble metric plus its 3h and 4h readings, so c_min extrapolates to zero smoothing), and the same at 1/160
# The 1/40 and 0.01 runs of the same settings ran on the CPU. Runs that share the GPU give wall times that are not the
# code's speed. Set-up: benchmarks/gpu_session30b.sh's three calls; then
#   DEADLINE=540 bash benchmarks/gpu_session31.sh          (ran on an H200: 273 s)
#   PART=b DEADLINE=520 bash benchmarks/gpu_session31.sh   (the h = 1.3 dx runs below; ran: 231 s)
#   PART=c DEADLINE=420 bash benchmarks/gpu_session31.sh   (h = 1.2 dx and 1.5 dx; ran: 217 s)
# Between the two parts, two calls on the same warm machine were typed by hand (each three runs side by side, to t = 3 s):
#   benchmarks/circularity_smoothing.py --dx 1/40 (member 0), 1/80 (member 1), 1/160 (member 1) --device cuda
#       --set shifting.form="fickian" --set surface_tension.fringe="extend" --set solver.h_factor=1.3      (118.5 s)
#   benchmarks/circularity_smoothing.py --dx 1/40, 1/80, 1/160 (member 0) --device cuda --set solver.h_factor=1.3   (136.8 s)
# Their files are in benchmarks/results/gpu_2026-12-24b/ (fe13_*: Fickian + extend at h = 1.3 dx; xu13_*: the case's Xu shift;
# renamed there from this script's h13_*_fe and xh13_*).
# Everything comes back as $OUT/runs.tgz (metrics.csv, resolved.toml, run.log, stdout; RT's last VTK frame and run.pvd);
# a run that did not finish leaves its checkpoints in /root/runs for a resume in the next call on the same machine.
. "$(dirname "$0")/gpu_stage.sh"
FICK='shifting.form="fickian"' EXT='surface_tension.fringe="extend"'
launch() {  # name command...
  local name=$1; shift
  mkdir -p "$W/$name"
  (timeout "$(left)" "$@" > "$W/$name.stdout.txt" 2>&1
   echo "$name rc $? after $(( $(date +%s) - start )) s") &
}
if [ "${PART:-a}" = b ]; then
  # PART=b (the next lease): solver.h_factor = 1.3 with the case's own shift (Xu, fringe "drop"), which the first part's probe
  # (and its 1/40 / 1/80 / 1/160 runs made by hand the same way) showed to make all three TC1 errors fall: round-off
  # members 1 and 2 at 1/80 and 1/160, and TC2 at 1/80
  launch tc2_80_h13 python3 -m warpsph run cases/bubble_hysing_tc2.toml --dx 1/80 --device cuda --no-vtk --quiet \
    --out "$W/tc2_80_h13" --set solver.h_factor=1.3
  for spec in 80:1 80:2 160:1 160:2; do
    dx=${spec%:*} m=${spec#*:}
    launch "xh13_${dx}_m$m" python3 benchmarks/circularity_smoothing.py --dx "1/$dx" --t-end 3 --device cuda --member "$m" \
      --out "$W/xh13_${dx}_m$m" --set solver.h_factor=1.3
  done
  wait
  cd "$W" && tar czf "$OUT/runs_b.tgz" --exclude=checkpoints . && ls -la "$OUT"
  exit 0
fi
if [ "${PART:-a}" = c ]; then
  # PART=c (the third lease): TC1 at h = 1.2 dx and 1.5 dx, the case's Xu shift, member 0 (1/80 at 1.5 dx ran on the CPU)
  for spec in 1.2:40 1.2:80 1.2:160 1.5:40 1.5:160; do
    hf=${spec%:*} dx=${spec#*:}
    launch "xu${hf/./}_$dx" timeout 400 python3 benchmarks/circularity_smoothing.py --dx "1/$dx" --t-end 3 --device cuda \
      --out "$W/xu${hf/./}_$dx" --set solver.h_factor="$hf"
  done
  wait
  cd "$W" && tar czf "$OUT/runs_c.tgz" --exclude=checkpoints --exclude=final.npz . && ls -la "$OUT"
  exit 0
fi
resume=(); [ -f "$W/tc2_80_fe/resolved.toml" ] && resume=(--resume)
launch rt_005_f python3 -m warpsph run cases/rayleigh_taylor.toml --dx 0.005 --device cuda --quiet --overwrite \
  --out "$W/rt_005_f" --set "$FICK"
launch tc2_80_fe python3 -m warpsph run cases/bubble_hysing_tc2.toml --dx 1/80 --device cuda --no-vtk --quiet \
  "${resume[@]}" --out "$W/tc2_80_fe" --set "$FICK" --set "$EXT"
for dx in 80 160; do
  launch "h13_${dx}_fe" python3 benchmarks/circularity_smoothing.py --dx "1/$dx" --t-end 3 --device cuda \
    --out "$W/h13_${dx}_fe" --set "$FICK" --set "$EXT" --set solver.h_factor=1.3
done
wait
cd "$W" && tar czf "$OUT/runs.tgz" --exclude=checkpoints --exclude='frames/frame_0000*' --exclude='frames/frame_0001*' \
  --exclude='frames/frame_0002*' --exclude='frames/frame_0003*' --exclude='frames/frame_0004*' . && ls -la "$OUT"
echo "session 31 done after $(( $(date +%s) - start )) s"
