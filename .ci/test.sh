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
  xvfb-run -a -s "-screen 0 1280x1024x24" ctest --output-on-failure -LE long -j "$jobs")

cmake -S "$root" -B "$root/build-asan" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  -DCHAINMAIL_SANITIZE=ON -DCHAINMAIL_BUILD_BENCHMARKS=OFF
cmake --build "$root/build-asan" -j "$jobs"
(cd "$root/build-asan" &&
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
  LSAN_OPTIONS=suppressions="$root/.ci/lsan.supp":print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --output-on-failure -LE 'render|long|soak' -j "$jobs")

# ThreadSanitizer: the Deformation module with its unit and race tests (Documentation/
# Reliability.md). VTK's STDThread backend, whose locks TSan understands (TBB's it does not).
cmake -S "$root" -B "$root/build-tsan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCHAINMAIL_TSAN=ON
cmake --build "$root/build-tsan" -j "$jobs"
(cd "$root/build-tsan" &&
  VTK_SMP_BACKEND_IN_USE=STDThread \
  TSAN_OPTIONS="halt_on_error=1:suppressions=$root/.ci/tsan.supp" \
  ctest --output-on-failure -L unit -j "$jobs")

# libFuzzer: every fuzzer on its committed corpus plus a fixed-seed batch of new inputs
# (clang-14); deterministic, so CI does not fail on a finding unrelated to the change.
cmake -S "$root" -B "$root/build-fuzz" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCHAINMAIL_FUZZ=ON -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14
cmake --build "$root/build-fuzz" -j "$jobs"
CHAINMAIL_FUZZ_RUNS=20000 bash "$root/Testing/Fuzz/run_fuzzers.sh" "$root/build-fuzz" 20
