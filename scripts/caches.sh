# Sourced by scripts/main.sh and scripts/test.sh after setup: the two caches that make a new
# clone's run fast.
# - sccache (setup.sh's build tools, .venv/build-tools; its cache under ~/.cache/sccache) in front of
#   rustc, so that a new clone or another profile compiles only this crate again, not its
#   dependencies. Not when RUSTC_WRAPPER is set already, nor with EPS_SCCACHE=0.
# - Python's bytecode in .venv/pycache: where PYTHONDONTWRITEBYTECODE is set (as on some CI
#   machines) every Python process would otherwise compile numpy, scipy and matplotlib again
#   (about 5 s each here); the prefix keeps the bytecode out of the source tree.
if [ -z "${RUSTC_WRAPPER:-}" ] && [ "${EPS_SCCACHE:-1}" != 0 ] && [ -x .venv/build-tools/bin/sccache ]; then
  export RUSTC_WRAPPER="$(readlink -f .venv/build-tools/bin/sccache)"
  # a server started here ends by itself when idle, not at the end of the script
  export SCCACHE_IDLE_TIMEOUT="${SCCACHE_IDLE_TIMEOUT:-120}"
fi
unset PYTHONDONTWRITEBYTECODE
export PYTHONPYCACHEPREFIX="$PWD/.venv/pycache"
