#!/usr/bin/env bash
# Installs what a fresh machine lacks for building and testing:
# - libclang (bindgen in fmi-sys generates the FMI bindings at build time),
# - libtbb12 (ecospy's engine) and, where ../shared/peers/OMSimulator is, libicu72 (its ICU),
# - a Python venv (.venv) with the pinned packages of requirements.txt, and the build tools
#   of requirements-build.txt (cargo-zigbuild and zig: FMU binaries for glibc 2.17; sccache)
#   in a venv under ~/.cache/eps_testbed that .venv/build-tools points at,
# - the scenario layer (pyproject.toml: the `eps` package of python/ and its commands,
#   eps-parking and the others) into .venv, editable,
# - the compiled master (tools/run), built and linked as .venv/bin/eps-run, and rig-emulator
#   (the rig over UDP), as .venv/bin/rig-emulator.
# Safe to run repeatedly: it only installs what is missing or changed.
set -euo pipefail
cd "$(dirname "$0")/.."

# apt_install PACKAGE: installs a Debian package (as root, or through sudo)
apt_install() {
  echo "setup: installing $1"
  local sudo_cmd=""
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi
  if [ -z "${apt_updated:-}" ]; then $sudo_cmd apt-get update -qq; apt_updated=1; fi
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "$1" >/dev/null
}
has_library() { ldconfig -p 2>/dev/null | grep -E "$1" >/dev/null; }

has_library 'libclang(-[0-9.]+)?\.so' || apt_install libclang-dev
# ecos (ecospy, the SSP importer the tests run) links Intel TBB
has_library 'libtbb\.so\.12' || apt_install libtbb12
# the OMSimulator build beside the checkout (../shared/peers) links ICU 72
if [ -x ../shared/peers/OMSimulator ] && ! has_library 'libicuuc\.so\.72'; then apt_install libicu72; fi

command -v cargo >/dev/null || { echo "setup: cargo not found (install Rust with rustup)" >&2; exit 1; }

# the installer of the venvs (PyPI): pinned like the requirements
UV_VERSION=0.13.8
cache="${XDG_CACHE_HOME:-$HOME/.cache}/eps_testbed"
# uv makes a venv and installs the pinned wheels from its cache in seconds, where pip
# unpacks every wheel again (about a minute); it lives in a venv of its own under the user's
# cache, made once; pip stays the fallback. Unlike pip it compiles no bytecode at install:
# Python writes it as it imports (scripts/caches.sh keeps it in .venv/pycache).
uv_home="$cache/uv-$UV_VERSION"
if [ ! -x "$uv_home/bin/uv" ]; then
  rm -rf "$uv_home"
  python3 -m venv "$uv_home" && "$uv_home/bin/python" -m pip install -q --disable-pip-version-check "uv==$UV_VERSION" ||
    rm -rf "$uv_home"
fi

# make_venv DIR REQUIREMENTS: a venv at DIR with the pinned packages of REQUIREMENTS
make_venv() {
  rm -rf "$1"
  if [ -x "$uv_home/bin/uv" ] && "$uv_home/bin/uv" venv -q --seed --python python3 "$1" &&
    UV_NATIVE_TLS=1 "$uv_home/bin/uv" pip install -q --python "$1/bin/python" -r "$2"; then
    return 0
  fi
  echo "setup: uv could not make $1; making it with pip"
  rm -rf "$1"
  python3 -m venv "$1"
  "$1/bin/python" -m pip install -q --disable-pip-version-check -r "$2"
}

# The build tools (cargo-zigbuild, zig, sccache) in a venv of their own under the user's
# cache, one per version of requirements-build.txt, shared by every clone: cargo-zigbuild
# names the linker by its own and zig's paths, so tools inside a clone's .venv would make
# every clone's compilations look new to sccache. .venv/build-tools points at it.
tools="$cache/build-tools-$(echo "uv $UV_VERSION" | cat - requirements-build.txt | sha256sum | cut -c1-16)"
if [ ! -x "$tools/bin/cargo-zigbuild" ] || [ ! -x "$tools/bin/sccache" ]; then
  echo "setup: creating $tools with requirements-build.txt"
  mkdir -p "$cache"
  make_venv "$tools" requirements-build.txt
fi

want=$(echo "uv $UV_VERSION $tools" | cat - requirements.txt | sha256sum | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat .venv/.requirements.sha 2>/dev/null)" != "$want" ]; then
  echo "setup: creating .venv with requirements.txt"
  make_venv .venv requirements.txt
  echo "$want" > .venv/.requirements.sha
fi
ln -sfn "$tools" .venv/build-tools

# The `eps` package, editable: .venv's site-packages points at python/ of this checkout, and
# .venv/bin gets a command per scenario. Built with the pinned setuptools of the venv (no
# build environment to fetch); made again when pyproject.toml or the checkout's place changes.
want=$(echo "$PWD" | cat - pyproject.toml | sha256sum | cut -d' ' -f1)
if [ "$(cat .venv/.package.sha 2>/dev/null)" != "$want" ] || [ ! -x .venv/bin/eps-parking ]; then
  echo "setup: installing the eps package (pyproject.toml) into .venv"
  if ! { [ -x "$uv_home/bin/uv" ] && "$uv_home/bin/uv" pip install -q --python .venv/bin/python \
    --no-deps --no-build-isolation -e .; }; then
    .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
  fi
  echo "$want" > .venv/.package.sha
fi

# The compiled master (tools/run) as a command beside the scenarios': `eps-run`, which the
# scenarios' and studies' native runs start (eps.native). A link to cargo's build, so that a
# rebuild is what runs; cargo builds nothing when it is up to date. Built through the
# compiler cache when there is one (scripts/caches.sh).
(
  source scripts/caches.sh
  cargo build --release --quiet -p eps_run --bin eps-run
  # the rig over UDP (eps-parking --adapter udp, eps-real-time) plays against it
  cargo build --release --quiet --bin rig-emulator
)
ln -sfn "$(readlink -f "${CARGO_TARGET_DIR:-target}/release/eps-run")" .venv/bin/eps-run
ln -sfn "$(readlink -f "${CARGO_TARGET_DIR:-target}/release/rig-emulator")" .venv/bin/rig-emulator
