add_executable(chainmail_unit_tests
  ChainMailTestUtilities.cxx
  TestChainMailLattice.cxx
  TestChainMailFilter.cxx
  TestChainMailTissue.cxx
  TestChainMailAnchored.cxx
  TestChainMailCut.cxx
  TestChainMailMoveList.cxx)
target_link_libraries(chainmail_unit_tests PRIVATE
  ChainMail::Deformation
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::CommonExecutionModel
  VTK::FiltersExtraction
  GTest::gtest_main)
target_compile_options(chainmail_unit_tests PRIVATE ${CHAINMAIL_WARNING_FLAGS})
gtest_discover_tests(chainmail_unit_tests
  PROPERTIES LABELS "unit"
  DISCOVERY_TIMEOUT 60)
