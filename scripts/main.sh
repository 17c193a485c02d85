#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, build every FMU (FMI 2 and 3)
# into fmus/, run the block scenarios and the paper's parking manoeuvre (closed loop, six
# FMUs with the hardware adapter's simulated rig) through fmpy, with CSVs and plots in out/
# and a summary table of the errors; then the cornering manoeuvre (paper Case 2, see the README
# for what is not yet as in the paper).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo run --release --bin package
cargo build --release --bins
.venv/bin/python tests/scenarios/eps_step_response.py --out out/eps_step_response
.venv/bin/python tests/scenarios/front_assembly_sweep.py --out out/front_assembly
.venv/bin/python tests/scenarios/parking.py --variant nominal --out out/parking
.venv/bin/python tests/scenarios/cornering.py --variant nominal --out out/cornering
