#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, build every FMU (FMI 2 and 3)
# into fmus/, and run the current main scenario through fmpy, with a CSV and a plot in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo run --release --bin package
.venv/bin/python tests/scenarios/eps_step_response.py --out out/eps_step_response
.venv/bin/python tests/scenarios/front_assembly_sweep.py --out out/front_assembly
