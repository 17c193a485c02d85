#!/usr/bin/env bash
# Installs what a fresh machine lacks for building and testing:
# - libclang (bindgen in fmi-sys generates the FMI bindings at build time),
# - a Python venv (.venv) with the pinned packages of requirements.txt and the build tools
#   of requirements-build.txt (cargo-zigbuild and zig: FMU binaries for glibc 2.17).
# Safe to run repeatedly: it only installs what is missing or changed.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! ldconfig -p 2>/dev/null | grep -qE 'libclang(-[0-9.]+)?\.so'; then
  echo "setup: installing libclang-dev"
  sudo_cmd=""
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq libclang-dev >/dev/null
fi

command -v cargo >/dev/null || { echo "setup: cargo not found (install Rust with rustup)" >&2; exit 1; }

want=$(cat requirements.txt requirements-build.txt | sha256sum | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat .venv/.requirements.sha 2>/dev/null)" != "$want" ]; then
  echo "setup: creating .venv with requirements.txt and requirements-build.txt"
  python3 -m venv .venv
  .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt -r requirements-build.txt
  echo "$want" > .venv/.requirements.sha
fi
