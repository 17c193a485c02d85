#!/usr/bin/env bash
# `cargo run --release --bin package`, faster: the FMU library (cargo-zigbuild, the portable
# target, profile `fmu`: fat LTO, one codegen unit, mostly one core) and the package command
# (the host, profile `release`, in target/tools) are built at the same time, on two cores;
# the command then finds the library built and packs it. Arguments go to the package
# command (--out DIR, --debug, --host-toolchain). Without cargo-zigbuild (scripts/setup.sh
# installs it), with EPS_TOOLCHAIN=host, --host-toolchain or --debug this is
# `cargo run --release --bin package` itself.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/build-tools/bin/cargo-zigbuild ] || [ "${EPS_TOOLCHAIN:-}" = host ] || [[ " $* " == *" --host-toolchain "* ]] ||
  [[ " $* " == *" --debug "* ]]; then
  exec cargo run --release --bin package -- "$@"
fi
# the tools by their own path, not through the clone's link: cargo-zigbuild names the linker
# by it, and the same name in every clone lets sccache reuse the compiled dependencies
PATH="$(readlink -f .venv/build-tools)/bin:$PATH" \
  cargo zigbuild --profile fmu --target x86_64-unknown-linux-gnu.2.17 --lib &
library=$!
tools="${CARGO_TARGET_DIR:-target}/tools"
if ! CARGO_TARGET_DIR="$tools" cargo build --quiet --release --bin package; then
  wait "$library" || true
  exit 1
fi
wait "$library"
exec "$tools/release/package" "$@"
