#!/usr/bin/env bash
# Every test: formatting and lints, the Rust unit and C-ABI tests (against the packaged
# FMUs), and the Python tests (fmpy, OSP libcosim, scenarios).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/stages.sh
stage "setup (system packages, Python venv)" bash scripts/setup.sh
source scripts/caches.sh
stage "cargo fmt --check" cargo fmt --all -- --check
# clippy and the build of the tests run beside the packaging, whose fat-LTO build of the
# library keeps one core busy (the three use different target folders: no lock between
# them); their output follows the packaging's
mkdir -p target
cargo clippy --all-targets -- -D warnings >target/clippy.log 2>&1 &
clippy=$!
# cargo test also builds the binaries (rig-emulator, for the UDP tests)
cargo test --release --no-run >target/test-build.log 2>&1 &
test_build=$!
trap 'kill "$clippy" "$test_build" 2>/dev/null || true' EXIT
finish() {
  local rc=0
  wait "$1" || rc=$?
  cat "$2"
  return "$rc"
}
stage "package the FMUs and the rigs (clippy and the tests' build beside it)" bash scripts/package.sh
stage "cargo clippy (the rest of it, started with the packaging)" finish "$clippy" target/clippy.log
stage "build the tests (the rest of it, started with the packaging)" finish "$test_build" target/test-build.log
stage "cargo test" cargo test --release
# two workers (this machine's cores), a test file to each in turn: a file's fixtures (the
# shared runs of a scenario) are computed once
stage "pytest" .venv/bin/python -m pytest -q -n 2 --dist loadfile
stages_done
