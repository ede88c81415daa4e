# ChainMail::ImageIO: scans in every format, segmentation, scan to grid, deformed image.
add_library(chainmail_scan_test_utilities STATIC ChainMailScanPhantom.cxx)
target_link_libraries(chainmail_scan_test_utilities PUBLIC
  ChainMail::ImageIO
  VTK::CommonCore
  VTK::CommonDataModel
  GTest::gtest)
target_include_directories(chainmail_scan_test_utilities PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(chainmail_scan_test_utilities PRIVATE ${CHAINMAIL_WARNING_FLAGS})

add_executable(chainmail_imageio_tests
  TestChainMailScanIO.cxx
  TestChainMailScanPipeline.cxx
  TestChainMailScanWriterOptions.cxx)
target_link_libraries(chainmail_imageio_tests PRIVATE
  chainmail_scan_test_utilities
  ChainMail::Deformation
  ChainMail::ImageIO
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::CommonExecutionModel
  GTest::gtest_main)
target_compile_options(chainmail_imageio_tests PRIVATE ${CHAINMAIL_WARNING_FLAGS})
target_compile_definitions(chainmail_imageio_tests PRIVATE
  "CHAINMAIL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
gtest_discover_tests(chainmail_imageio_tests
  PROPERTIES LABELS "imageio" TIMEOUT 120
  DISCOVERY_TIMEOUT 60)
