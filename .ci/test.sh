#!/usr/bin/env bash
# The README's test command: install what is missing, build Release and the sanitizer
# build, run the whole suite (rendering tests under Xvfb; the sanitizer build runs the
# tests that do not render).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/.ci/install-deps.sh"
jobs=$(nproc)

cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$root/build" -j "$jobs"
(cd "$root/build" &&
  xvfb-run -a -s "-screen 0 1280x1024x24" ctest --output-on-failure -j "$jobs")

cmake -S "$root" -B "$root/build-asan" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  -DCHAINMAIL_SANITIZE=ON -DCHAINMAIL_BUILD_BENCHMARKS=OFF
cmake --build "$root/build-asan" -j "$jobs"
(cd "$root/build-asan" &&
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
  LSAN_OPTIONS=suppressions="$root/.ci/lsan.supp":print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --output-on-failure -LE render -j "$jobs")
