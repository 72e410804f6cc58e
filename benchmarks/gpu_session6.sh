#!/usr/bin/env bash
# GPU session 6 (2026-12-13, night): Hysing TC1 (and TC2) with the PPE's density-invariance term
# (solver.density_relaxation; docs/stability.md section 7, docs/validation.md section 2).
# Usage (after the two set-up calls of ../shared/device/README.md):
#   RUNS="tc1:1/160 tc1:1/320" SETS="solver.density_relaxation=0.01" DEADLINE=560 bash benchmarks/gpu_session6.sh
# The same set of --set values for every run (space-separated); the runs go through gpu_session7.sh, whose entries
# are case:dx:tag:sets, with the tag made from SETS, so run folders keep session 6's names.
SETS=${SETS:-solver.density_relaxation=0.01}
TAG=${TAG:-$(echo "$SETS" | tr ' =/' '_-_' )}
sets=$(echo "$SETS" | tr ' ' ','); [ -z "$sets" ] && sets="-"
entries=""; for r in ${RUNS:-tc1:1/160}; do entries="$entries $r:$TAG:$sets"; done
RUNS="$entries" exec bash "$(dirname "$0")/gpu_session7.sh"
