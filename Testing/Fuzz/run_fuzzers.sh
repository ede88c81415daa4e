#!/usr/bin/env bash
# Run every fuzzer of a CHAINMAIL_FUZZ build for SECONDS each (default 10) on a copy of its
# committed corpus, and print the executions each ran. Exit 1 when one finds a crash, leak,
# sanitizer report or timeout (its reproducer stays in the work folder, printed).
#   Testing/Fuzz/run_fuzzers.sh BUILD_DIR [SECONDS] [FUZZER...]
# With CHAINMAIL_FUZZ_RUNS=N each fuzzer runs at most N inputs from a fixed seed (CI): the
# same inputs on every run, so a green run stays green and only new code can find something.
# The two cheapest parsers (moves, options: ~10^4 inputs/s) get 5 times that budget.
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build=${1:?usage: run_fuzzers.sh BUILD_DIR [SECONDS] [FUZZER...]}
seconds=${2:-10}
shift $(($# >= 2 ? 2 : 1))
fuzzers=("$@")
if [ ${#fuzzers[@]} -eq 0 ]; then
  fuzzers=(moves options tissue_table grid scan deformation)
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/chainmail-fuzz-XXXXXX")
status=0
for name in "${fuzzers[@]}"; do
  exe="$build/bin/chainmail_fuzz_$name"
  if [ ! -x "$exe" ]; then
    echo "chainmail_fuzz_$name: not built" >&2
    status=1
    continue
  fi
  mkdir -p "$work/$name/corpus" "$work/$name/artifacts"
  cp "$here/corpus/$name/"* "$work/$name/corpus/" 2>/dev/null || true
  # VTK's libraries have no frame pointers: with the fast unwinder a leak's stack stops in
  # VTK, short of the vtkXMLReader frames lsan.supp names, so the grid fuzzer unwinds slowly.
  unwind=
  [ "$name" = grid ] && unwind=:fast_unwind_on_malloc=0
  budget=${CHAINMAIL_FUZZ_RUNS:-}
  case "$name" in moves | options) budget=${budget:+$((budget * 5))} ;; esac
  # One line per fuzzer: its executions and whether it found anything.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1$unwind UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    LSAN_OPTIONS=suppressions="$here/lsan.supp":print_suppressions=0 \
    "$exe" -max_total_time="$seconds" ${budget:+-runs=$budget -seed=1} -timeout=20 -rss_limit_mb=2560 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$work/$name/artifacts/" "$work/$name/corpus" \
    > "$work/$name/log" 2>&1
  rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$name/log" | grep -o '[0-9]*$')
  if [ $rc -ne 0 ]; then
    echo "chainmail_fuzz_$name: FOUND a problem after ${runs:-?} executions (log: $work/$name/log)"
    grep -m3 -E 'ERROR|SUMMARY|invariant|Test unit written' "$work/$name/log"
    status=1
  else
    echo "chainmail_fuzz_$name: ${runs:-?} executions in ${seconds} s, nothing found"
  fi
done
[ $status -eq 0 ] && rm -rf "$work"
exit $status
