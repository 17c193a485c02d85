#!/usr/bin/env bash
# Runs every fuzzing target (fuzz/, docs/fuzzing.md) under libFuzzer with AddressSanitizer
# (and its leak check) for SECONDS each (default 60), or the targets named; prints per
# target the executions, the coverage, the corpus and the crashes. Not part of the test
# command: it needs the nightly toolchain and cargo-fuzz (installed from crates.io here
# when missing). New inputs go into fuzz/work/<target> (not tracked); the committed seeds
# in fuzz/corpus/<target> are read, not written; a crash is left in
# fuzz/artifacts/<target>/ and belongs, once fixed, in fuzz/regressions/<target>/.
#
#   scripts/fuzz.sh [SECONDS] [TARGET ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(rig state files fmi)
fi
if ! rustup toolchain list | grep -q '^nightly'; then
  echo "fuzz.sh: needs the nightly toolchain (rustup toolchain install nightly)" >&2
  exit 2
fi
if ! command -v cargo-fuzz >/dev/null; then
  cargo install cargo-fuzz --locked
fi
mkdir -p fuzz/work fuzz/artifacts
summary=()
for t in "${targets[@]}"; do
  mkdir -p "fuzz/work/$t" "fuzz/artifacts/$t"
  log="fuzz/work/$t.log"
  status=0
  began=$(date +%s)
  cargo +nightly fuzz run --fuzz-dir fuzz --features libfuzzer "$t" "fuzz/work/$t" "fuzz/corpus/$t" -- \
    -max_total_time="$seconds" -print_final_stats=1 -detect_leaks=1 -rss_limit_mb=4096 -timeout=10 \
    -artifact_prefix="fuzz/artifacts/$t/" >"$log" 2>&1 || status=$?
  took=$(($(date +%s) - began))
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  if [ -z "$rate" ] && [ -n "$runs" ] && [ "$took" -gt 0 ]; then
    rate=$((runs / took))
  fi
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1 || true)
  corpus=$(find "fuzz/work/$t" -type f | wc -l)
  crashes=$(find "fuzz/artifacts/$t" -type f | wc -l)
  line="$t: ${runs:-?} executions (${rate:-?}/s) in ${took} s (the build included), ${cov:-no coverage line}, corpus $corpus new inputs, crashes $crashes, exit $status"
  echo "$line"
  summary+=("$line")
  if [ "$status" -ne 0 ]; then
    grep -m5 -E 'ERROR: |panicked at|SUMMARY' "$log" || true
  fi
done
echo "== fuzz.sh $(date -u +%Y-%m-%dT%H:%MZ), $seconds s per target"
printf '%s\n' "${summary[@]}"
