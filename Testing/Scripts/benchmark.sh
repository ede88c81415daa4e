#!/usr/bin/env bash
# Build the ChainMail benchmarks (Release), run them and the memory probe, and write
# Documentation/scaling.png and a summary. One command, from anywhere:
#
#   Testing/Scripts/benchmark.sh
#
# Environment (all optional):
#   BUILD_DIR      build directory            (default: <repo>/build-bench)
#   RESULTS_DIR    where the JSON goes        (default: $BUILD_DIR/benchmark-results)
#   REPETITIONS    benchmark repetitions      (default: 3; the summary uses medians)
#   FILTER         --benchmark_filter regex   (default: all)
#   MEMORY_N       large grid of the probe    (default: 256; the baseline is 8)
#   PLOT           the plot to write          (default: <repo>/Documentation/scaling.png)
#   PYTHON         a Python with matplotlib   (default: the first of python3, /usr/bin/python3
#                  that imports matplotlib; Debian: apt-get install python3-matplotlib)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build-bench}"
RESULTS_DIR="${RESULTS_DIR:-$BUILD_DIR/benchmark-results}"
REPETITIONS="${REPETITIONS:-3}"
FILTER="${FILTER:-.}"
MEMORY_N="${MEMORY_N:-256}"
BASE_N=8
PLOT="${PLOT:-$ROOT/Documentation/scaling.png}"

generator=()
if command -v ninja >/dev/null 2>&1; then
  generator=(-G Ninja)
fi

echo "== configure and build (Release) in $BUILD_DIR"
if [ -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCHAINMAIL_BUILD_BENCHMARKS=ON >/dev/null
else
  cmake -S "$ROOT" -B "$BUILD_DIR" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DCHAINMAIL_BUILD_BENCHMARKS=ON >/dev/null
fi
cmake --build "$BUILD_DIR" --target chainmail_benchmarks chainmail_memory_probe

bench="$BUILD_DIR/bin/chainmail_benchmarks"
probe="$BUILD_DIR/bin/chainmail_memory_probe"
mkdir -p "$RESULTS_DIR"

echo "== benchmarks ($REPETITIONS repetitions; one thread)"
"$bench" --benchmark_filter="$FILTER" --benchmark_repetitions="$REPETITIONS" \
  --benchmark_display_aggregates_only=true \
  --benchmark_out="$RESULTS_DIR/benchmarks.json" --benchmark_out_format=json

# Peak resident set size of the probe in KiB: /usr/bin/time -v when it exists, else the
# probe's own VmHWM (the same figure, read from /proc/self/status).
peak_rss_kib() {
  local n="$1" log="$RESULTS_DIR/memory_probe_$1.txt"
  local status=0 kib
  if [ -x /usr/bin/time ]; then
    /usr/bin/time -v "$probe" "$n" 4 >"$log" 2>&1 || status=$?
    kib="$(sed -n 's/^[[:space:]]*Maximum resident set size (kbytes): *//p' "$log")"
  else
    "$probe" "$n" 4 >"$log" 2>&1 || status=$?
    kib="$(sed -n 's/.*vm_hwm_kib=\([0-9]*\).*/\1/p' "$log")"
  fi
  if [ "$status" -ne 0 ] || [ -z "$kib" ]; then
    echo "memory probe failed for n = $n (status $status):" >&2
    cat "$log" >&2
    return 1
  fi
  echo "$kib"
}

echo "== memory probe (filter + input + output, n = $MEMORY_N and baseline n = $BASE_N)"
rss_base="$(peak_rss_kib "$BASE_N")" || exit 1
rss_big="$(peak_rss_kib "$MEMORY_N")" || exit 1
tool="/usr/bin/time -v"
[ -x /usr/bin/time ] || tool="VmHWM"
cat >"$RESULTS_DIR/memory.json" <<JSON
{
  "tool": "$tool",
  "n": $MEMORY_N,
  "baseline_n": $BASE_N,
  "max_rss_kib": $rss_big,
  "baseline_max_rss_kib": $rss_base
}
JSON
cat "$RESULTS_DIR/memory_probe_$MEMORY_N.txt"

echo "== plot and summary"
if [ -z "${PYTHON:-}" ]; then
  for candidate in python3 /usr/bin/python3; do
    if command -v "$candidate" >/dev/null 2>&1 && "$candidate" -c "import matplotlib" 2>/dev/null; then
      PYTHON="$candidate"
      break
    fi
  done
fi
if [ -z "${PYTHON:-}" ]; then
  echo "no Python with matplotlib found (set PYTHON=...); the results are in $RESULTS_DIR" >&2
  exit 1
fi
"$PYTHON" "$ROOT/Testing/Scripts/plot_scaling.py" \
  --benchmarks "$RESULTS_DIR/benchmarks.json" \
  --memory "$RESULTS_DIR/memory.json" \
  --plot "$PLOT" \
  --summary "$RESULTS_DIR/summary.md"
