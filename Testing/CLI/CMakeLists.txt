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
  "CHAINMAIL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\""
  "CHAINMAIL_TEST_VERSION=\"${PROJECT_VERSION}\"")
# The tests run the tool, so it must be built first.
add_dependencies(TestChainMailCLI chainmail)
gtest_discover_tests(TestChainMailCLI
  TEST_PREFIX ""
  PROPERTIES LABELS cli TIMEOUT 300)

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

# The Harden tests write gzip data themselves.
find_package(ZLIB REQUIRED)
target_link_libraries(TestChainMailCLI PRIVATE ZLIB::ZLIB)

# Hostile sweep (issue 12): about 675 generated bad inputs in nine classes (.vts, NRRD, NIfTI,
# MetaImage, moves/tables/options, outputs that alias inputs or each other, DICOM folders,
# .vti geometry, the third re-test's MetaImage and NIfTI fields); each must give
# one "chainmail: " line, exit 1 or 2, no output and no temporary left.
find_program(CHAINMAIL_PYTHON3 NAMES python3)
if (CHAINMAIL_PYTHON3)
  # Under the sanitizers each run is ~3x slower: every 4th case there.
  set(chainmail_sweep_subset)
  if (CHAINMAIL_SANITIZE)
    set(chainmail_sweep_subset --every 4)
  endif ()
  add_test(NAME Harden.HostileSweep
    COMMAND ${CHAINMAIL_PYTHON3} ${PROJECT_SOURCE_DIR}/Testing/Scripts/hostile_sweep.py
      $<TARGET_FILE:chainmail> ${chainmail_sweep_subset})
  set_tests_properties(Harden.HostileSweep PROPERTIES LABELS cli TIMEOUT 400)
endif ()

# The generators parse their command line: --help prints the usage (it once named the output
# file), a missing or extra argument is a usage error.
foreach (generator IN ITEMS make_block make_phantom)
  add_test(NAME Generators.${generator}.HelpPrintsUsage COMMAND chainmail_${generator} --help)
  set_tests_properties(Generators.${generator}.HelpPrintsUsage PROPERTIES
    LABELS cli PASS_REGULAR_EXPRESSION "Usage:.*OUTPUT")
  add_test(NAME Generators.${generator}.NoOutputIsAUsageError COMMAND chainmail_${generator})
  set_tests_properties(Generators.${generator}.NoOutputIsAUsageError PROPERTIES
    LABELS cli WILL_FAIL TRUE)
endforeach ()
