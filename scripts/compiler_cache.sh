# Sourced by scripts/main.sh and scripts/test.sh after setup: puts sccache (installed into
# .venv by setup.sh, its cache under ~/.cache/sccache) in front of rustc, so that a new
# clone or a changed profile compiles only this crate again, not its dependencies. Not
# when RUSTC_WRAPPER is set already, nor with EPS_SCCACHE=0.
if [ -z "${RUSTC_WRAPPER:-}" ] && [ "${EPS_SCCACHE:-1}" != 0 ] && [ -x .venv/bin/sccache ]; then
  export RUSTC_WRAPPER="$PWD/.venv/bin/sccache"
  # a server started here ends by itself when idle, not at the end of the script
  export SCCACHE_IDLE_TIMEOUT="${SCCACHE_IDLE_TIMEOUT:-120}"
fi
