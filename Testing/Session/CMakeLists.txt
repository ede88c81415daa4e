# ChainMail::Session: the viewer's logic, without a display (runs in the sanitizer build).
add_executable(chainmail_session_tests
  TestChainMailSession.cxx
  TestChainMailSessionParts.cxx
  TestChainMailSessionAnchored.cxx
  TestChainMailSessionPlay.cxx)
target_link_libraries(chainmail_session_tests PRIVATE
  chainmail_scan_test_utilities
  ChainMail::Session
  ChainMail::Deformation
  ChainMail::ImageIO
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::CommonExecutionModel
  VTK::IOXML
  GTest::gtest_main)
target_compile_options(chainmail_session_tests PRIVATE ${CHAINMAIL_WARNING_FLAGS})
target_compile_definitions(chainmail_session_tests PRIVATE
  "CHAINMAIL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
gtest_discover_tests(chainmail_session_tests
  PROPERTIES LABELS "session" TIMEOUT 300
  DISCOVERY_TIMEOUT 60)
