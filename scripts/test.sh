#!/usr/bin/env bash
# Every test: formatting and lints, the Rust unit and C-ABI tests (against the packaged
# FMUs), and the Python tests (fmpy, OSP libcosim, scenarios).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo fmt --all -- --check
cargo clippy --all-targets -- -D warnings
cargo run --release --bin package
cargo build --release --bins   # rig-emulator for the UDP tests
cargo test --release
.venv/bin/python -m pytest -q
