#!/usr/bin/env bash
# Every test: formatting and lints, the Rust unit and C-ABI tests (against the packaged
# FMUs), and the Python tests (fmpy, OSP libcosim, scenarios).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/stages.sh
stage "setup (system packages, Python venv)" bash scripts/setup.sh
source scripts/caches.sh
stage "cargo fmt --check" cargo fmt --all -- --check
# clippy runs beside the packaging, whose fat-LTO build of the library keeps one core busy
# (their target folders differ: no lock between them); its output follows the packaging's
mkdir -p target
cargo clippy --all-targets -- -D warnings >target/clippy.log 2>&1 &
clippy=$!
trap 'kill "$clippy" 2>/dev/null || true' EXIT
clippy_done() {
  local rc=0
  wait "$clippy" || rc=$?
  cat target/clippy.log
  return "$rc"
}
stage "package the FMUs and the rigs" bash scripts/package.sh
stage "cargo clippy (the rest of it, started with the packaging)" clippy_done
# cargo test also builds the binaries (rig-emulator, for the UDP tests)
stage "cargo test" cargo test --release
# two workers (this machine's cores), a test file to each in turn: a file's fixtures (the
# shared runs of a scenario) are computed once
stage "pytest" .venv/bin/python -m pytest -q -n 2 --dist loadfile
stages_done
