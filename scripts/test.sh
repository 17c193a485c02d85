#!/usr/bin/env bash
# Every test: formatting and lints, the Rust unit and C-ABI tests (against the packaged
# FMUs), and the Python tests (fmpy, OSP libcosim, scenarios).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/stages.sh
stage "setup (system packages, Python venv)" bash scripts/setup.sh
source scripts/caches.sh
stage "cargo fmt --check" cargo fmt --all -- --check
stage "cargo clippy" cargo clippy --all-targets -- -D warnings
stage "package the FMUs and the rigs" bash scripts/package.sh
stage "build the binaries (rig-emulator for the UDP tests)" cargo build --release --bins
stage "cargo test" cargo test --release
stage "pytest" .venv/bin/python -m pytest -q
stages_done
