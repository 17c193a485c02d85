#!/usr/bin/env bash
# `cargo run --release --bin package` in one build: the package command is compiled with the
# FMU library, for the same portable target and in the same profile (`fmu`), so that the
# library and its dependencies are compiled once; the command then finds the library built
# and packs it. The command is a crate of its own (tools/package), linked at opt-level 0.
# Arguments go to the package command (--out DIR, --debug, --host-toolchain).
# Without cargo-zigbuild (scripts/setup.sh installs it), with EPS_TOOLCHAIN=host or with
# --host-toolchain this is `cargo run --release --bin package` itself.
set -euo pipefail
cd "$(dirname "$0")/.."
target=x86_64-unknown-linux-gnu.2.17
if [ ! -x .venv/build-tools/bin/cargo-zigbuild ] || [ "${EPS_TOOLCHAIN:-}" = host ] || [[ " $* " == *" --host-toolchain "* ]] ||
  [[ " $* " == *" --debug "* ]]; then
  exec cargo run --release --bin package -- "$@"
fi
# the tools by their own path, not through the clone's link: cargo-zigbuild names the linker
# by it, and the same name in every clone lets sccache reuse the compiled dependencies
PATH="$(readlink -f .venv/build-tools)/bin:$PATH" cargo zigbuild --profile fmu --target "$target" -p eps_testbed --lib -p eps_package --bin package
exec "${CARGO_TARGET_DIR:-target}/x86_64-unknown-linux-gnu/fmu/package" "$@"
