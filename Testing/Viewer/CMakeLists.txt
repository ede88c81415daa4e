# ChainMailViewer's tests. The options test needs no display (it runs in the sanitizer build
# too); the window tests drive the real application under Xvfb (label "render") and compare
# pictures with Testing/Data/Baseline/ChainMailViewer*.png.
add_executable(chainmail_viewer_options_tests TestChainMailViewerOptions.cxx)
target_link_libraries(chainmail_viewer_options_tests PRIVATE ChainMailViewerLib GTest::gtest_main)
target_compile_options(chainmail_viewer_options_tests PRIVATE ${CHAINMAIL_WARNING_FLAGS})
gtest_discover_tests(chainmail_viewer_options_tests
  PROPERTIES LABELS "unit"
  DISCOVERY_TIMEOUT 60)

set(chainmail_viewer_temp_dir "${CMAKE_BINARY_DIR}/Testing/Temporary/Viewer")
add_executable(chainmail_viewer_tests
  ChainMailViewerTestUtilities.cxx
  TestChainMailViewer.cxx)
target_link_libraries(chainmail_viewer_tests PRIVATE
  ChainMailViewerLib
  chainmail_scan_test_utilities
  Qt5::Test
  VTK::IOImage
  VTK::ImagingCore
  GTest::gtest)
target_compile_definitions(chainmail_viewer_tests PRIVATE
  "CHAINMAIL_SOURCE_DATA_DIR=\"${CMAKE_SOURCE_DIR}/Data\""
  "CHAINMAIL_VIEWER_BASELINE_DIR=\"${CMAKE_SOURCE_DIR}/Testing/Data/Baseline\""
  "CHAINMAIL_VIEWER_TEMP_DIR=\"${chainmail_viewer_temp_dir}\"")
target_compile_options(chainmail_viewer_tests PRIVATE ${CHAINMAIL_WARNING_FLAGS})
vtk_module_autoinit(TARGETS chainmail_viewer_tests
  MODULES VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingOpenGL2)
# The QApplication is made when tests run, so listing them needs no X server.
gtest_discover_tests(chainmail_viewer_tests
  PROPERTIES LABELS "render" TIMEOUT 600 RUN_SERIAL TRUE
  DISCOVERY_TIMEOUT 60)

# Not a test: the move-to-frame timings of Documentation/Performance.md (run under Xvfb).
if (CHAINMAIL_BUILD_BENCHMARKS)
  add_executable(chainmail_viewer_benchmark ChainMailViewerBenchmark.cxx)
  target_link_libraries(chainmail_viewer_benchmark PRIVATE
    ChainMailViewerLib
    chainmail_scan_test_utilities)
  target_compile_definitions(chainmail_viewer_benchmark PRIVATE
    "CHAINMAIL_SOURCE_DATA_DIR=\"${CMAKE_SOURCE_DIR}/Data\"")
  target_compile_options(chainmail_viewer_benchmark PRIVATE ${CHAINMAIL_WARNING_FLAGS})
  vtk_module_autoinit(TARGETS chainmail_viewer_benchmark
    MODULES VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingOpenGL2)
endif ()
