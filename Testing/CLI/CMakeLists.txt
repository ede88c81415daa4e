# End-to-end tests of the chainmail tool: each test writes its inputs into a temporary
# directory, runs the built binary and checks exit status, stdout, stderr and the output.

add_executable(TestChainMailCLI TestChainMailCLI.cxx TestChainMailScanCLI.cxx
  TestChainMailHardening.cxx TestChainMailAnchoredCLI.cxx)
target_link_libraries(TestChainMailCLI PRIVATE
  chainmail_scan_test_utilities
  ChainMail::Deformation
  GTest::gtest_main
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::IOXML)
target_compile_options(TestChainMailCLI PRIVATE ${CHAINMAIL_WARNING_FLAGS})
target_compile_definitions(TestChainMailCLI PRIVATE
  "CHAINMAIL_EXE=\"$<TARGET_FILE:chainmail>\""
  "CHAINMAIL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
# The tests run the tool, so it must be built first.
add_dependencies(TestChainMailCLI chainmail)
gtest_discover_tests(TestChainMailCLI
  TEST_PREFIX ""
  PROPERTIES LABELS cli TIMEOUT 60)

# Generator of the shipped Data/block.vts (built so that it keeps compiling; not run here).
add_executable(chainmail_make_block make_block.cxx)
target_link_libraries(chainmail_make_block PRIVATE
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::IOXML)
target_compile_options(chainmail_make_block PRIVATE ${CHAINMAIL_WARNING_FLAGS})

# Generator of the shipped Data/phantom.vts (likewise built, not run).
add_executable(chainmail_make_phantom make_phantom.cxx)
target_link_libraries(chainmail_make_phantom PRIVATE
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::IOXML)
target_compile_options(chainmail_make_phantom PRIVATE ${CHAINMAIL_WARNING_FLAGS})
