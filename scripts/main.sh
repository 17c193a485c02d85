#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, build every FMU (FMI 2 and 3)
# into fmus/, run the block scenarios and the paper's parking manoeuvre (closed loop, six
# FMUs with the hardware adapter's simulated rig) through fmpy, with CSVs and plots in out/
# and a summary table of the errors; and the cornering manoeuvre (paper Case 2,
# docs/cornering.md), beside them.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/stages.sh
stage "setup (system packages, Python venv)" bash scripts/setup.sh
source scripts/caches.sh
stage "package the FMUs and the rigs" bash scripts/package.sh
# Case 2, the longest, runs beside the three others (two cores); its output follows theirs
mkdir -p out
.venv/bin/eps-cornering --variant nominal --out out/cornering >out/cornering.log 2>&1 &
cornering=$!
cornering_done() {
  local rc=0
  wait "$cornering" || rc=$?
  cat out/cornering.log
  return "$rc"
}
stage "EpsPlant step response" .venv/bin/eps-step-response --out out/eps_step_response
stage "FrontAssembly sweep" .venv/bin/eps-front-assembly-sweep --out out/front_assembly
stage "Case 1: parking" .venv/bin/eps-parking --variant nominal --out out/parking
stage "Case 2: cornering (the rest of it, started with the step response)" cornering_done
stages_done
