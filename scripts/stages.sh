# Sourced by scripts/main.sh and scripts/test.sh: `stage NAME COMMAND...` runs a command
# under a line that says which stage is running, and then how long it took; `stages_done`
# prints every stage's time at the end. A failing command ends the script there (set -e),
# its stage line the last one printed.
STAGE_TIMES=()

stage() {
  local name=$1
  shift
  echo "== $name"
  local t0 ms took
  t0=$(date +%s%N)
  "$@"
  ms=$((($(date +%s%N) - t0) / 1000000))
  took="$((ms / 1000)).$(((ms % 1000) / 100)) s"
  STAGE_TIMES+=("$(printf '%10s  %s' "$took" "$name")")
  echo "== $name: $took"
}

stages_done() {
  echo "== stage times"
  printf '%s\n' "${STAGE_TIMES[@]}"
}
