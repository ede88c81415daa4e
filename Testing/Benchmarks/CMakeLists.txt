# Benchmarks: Google Benchmark programs for the ChainMail core and filter, and a memory
# probe. Testing/Scripts/benchmark.sh builds and runs them (see Documentation/Performance.md).
find_package(benchmark REQUIRED)

add_executable(chainmail_benchmarks ChainMailBenchmarks.cxx ChainMailTissueBenchmarks.cxx)
target_link_libraries(chainmail_benchmarks PRIVATE
  ChainMail::Deformation
  VTK::CommonCore
  VTK::CommonDataModel
  benchmark::benchmark)
target_compile_options(chainmail_benchmarks PRIVATE ${CHAINMAIL_WARNING_FLAGS})

add_executable(chainmail_memory_probe ChainMailMemoryProbe.cxx)
target_link_libraries(chainmail_memory_probe PRIVATE
  ChainMail::Deformation
  VTK::CommonCore
  VTK::CommonDataModel)
target_compile_options(chainmail_memory_probe PRIVATE ${CHAINMAIL_WARNING_FLAGS})

# Smoke tests: the small cases run (a failed check prints "ERROR OCCURRED"), the probe runs.
add_test(NAME chainmail_benchmarks_smoke
  COMMAND chainmail_benchmarks "--benchmark_filter=WorstCase/n:16/|Blocked|Filter"
    --benchmark_min_time=0.01)
set_tests_properties(chainmail_benchmarks_smoke PROPERTIES
  FAIL_REGULAR_EXPRESSION "ERROR OCCURRED"
  LABELS benchmark)
add_test(NAME chainmail_memory_probe_smoke COMMAND chainmail_memory_probe 16 4)
set_tests_properties(chainmail_memory_probe_smoke PROPERTIES LABELS benchmark)
