# Benchmarks: Google Benchmark programs for the ChainMail core and filter, and a memory
# probe. Testing/Scripts/benchmark.sh builds and runs them (see Documentation/Performance.md).
find_package(benchmark REQUIRED)

add_executable(chainmail_benchmarks ChainMailBenchmarks.cxx ChainMailTissueBenchmarks.cxx
  ChainMailScanBenchmarks.cxx)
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

# Scan to grid: time and peak memory (see the probe's header).
if (CHAINMAIL_ENABLE_IMAGEIO)
  add_executable(chainmail_scan_probe ChainMailScanProbe.cxx)
  target_link_libraries(chainmail_scan_probe PRIVATE
    ChainMail::ImageIO
    VTK::CommonCore
    VTK::CommonDataModel)
  target_compile_options(chainmail_scan_probe PRIVATE ${CHAINMAIL_WARNING_FLAGS})
  add_test(NAME chainmail_scan_probe_smoke
    COMMAND sh -c "mkdir -p scan-probe && $<TARGET_FILE:chainmail_scan_probe> write scan-probe 24 20 8 && $<TARGET_FILE:chainmail_scan_probe> build scan-probe/ct.dcm")
  set_tests_properties(chainmail_scan_probe_smoke PROPERTIES LABELS benchmark)
endif ()

# A mouse move through the viewer's session model: deformation and slice update.
if (CHAINMAIL_ENABLE_SESSION)
  add_executable(chainmail_session_benchmark ChainMailSessionBenchmarks.cxx)
  target_link_libraries(chainmail_session_benchmark PRIVATE
    ChainMail::Session
    ChainMail::ImageIO
    ChainMail::Deformation
    VTK::CommonCore
    VTK::CommonDataModel
    benchmark::benchmark)
  target_compile_options(chainmail_session_benchmark PRIVATE ${CHAINMAIL_WARNING_FLAGS})
  add_test(NAME chainmail_session_benchmark_smoke
    COMMAND chainmail_session_benchmark "--benchmark_filter=mrhead/stride:2"
      --benchmark_min_time=0.01)
  set_tests_properties(chainmail_session_benchmark_smoke PROPERTIES
    FAIL_REGULAR_EXPRESSION "ERROR OCCURRED"
    LABELS benchmark)
endif ()

# Cutting (issue 13): the scalpel sweep and the surface update after a cut (no rendering).
if (CHAINMAIL_ENABLE_INTERACTION)
  add_executable(chainmail_cut_benchmarks ChainMailCutBenchmarks.cxx)
  target_link_libraries(chainmail_cut_benchmarks PRIVATE
    ChainMail::Interaction
    ChainMail::Deformation
    VTK::CommonCore
    VTK::CommonDataModel
    benchmark::benchmark)
  target_compile_options(chainmail_cut_benchmarks PRIVATE ${CHAINMAIL_WARNING_FLAGS})
  add_test(NAME chainmail_cut_benchmarks_smoke
    COMMAND chainmail_cut_benchmarks "--benchmark_filter=CutSweep/n:64/"
      --benchmark_min_time=0.01)
  set_tests_properties(chainmail_cut_benchmarks_smoke PROPERTIES
    FAIL_REGULAR_EXPRESSION "ERROR OCCURRED"
    LABELS benchmark)
endif ()

# Frames while dragging with the grab widget's calls (renders: runs under Xvfb).
if (CHAINMAIL_ENABLE_INTERACTION)
  set(chainmail_interaction_bench_modules VTK::InteractionStyle VTK::RenderingOpenGL2
    VTK::RenderingFreeType)
  add_executable(chainmail_interaction_benchmark ChainMailInteractionBenchmarks.cxx)
  target_link_libraries(chainmail_interaction_benchmark PRIVATE
    ChainMail::Interaction
    ChainMail::Deformation
    VTK::CommonCore
    VTK::CommonDataModel
    VTK::RenderingCore
    ${chainmail_interaction_bench_modules})
  vtk_module_autoinit(TARGETS chainmail_interaction_benchmark
    MODULES ${chainmail_interaction_bench_modules})
  target_compile_options(chainmail_interaction_benchmark PRIVATE ${CHAINMAIL_WARNING_FLAGS})
  add_test(NAME chainmail_interaction_benchmark_smoke
    COMMAND chainmail_interaction_benchmark 16 10)
  set_tests_properties(chainmail_interaction_benchmark_smoke PROPERTIES
    LABELS "benchmark;render")
endif ()

# MoveElement + Update through vtkChainMailFilter against the bare lattice (issue 10 target 3).
add_executable(chainmail_filter_benchmarks ChainMailFilterBenchmarks.cxx)
target_link_libraries(chainmail_filter_benchmarks PRIVATE
  ChainMail::Deformation
  VTK::CommonCore
  VTK::CommonDataModel
  benchmark::benchmark)
target_compile_options(chainmail_filter_benchmarks PRIVATE ${CHAINMAIL_WARNING_FLAGS})
add_test(NAME chainmail_filter_benchmarks_smoke
  COMMAND chainmail_filter_benchmarks "--benchmark_filter=WorstCase" --benchmark_min_time=0.01)
set_tests_properties(chainmail_filter_benchmarks_smoke PROPERTIES
  FAIL_REGULAR_EXPRESSION "ERROR OCCURRED"
  LABELS benchmark)
