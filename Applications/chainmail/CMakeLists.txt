add_executable(chainmail
  chainmail.cxx
  chainmailFiles.cxx
  chainmailOptions.cxx
  chainmailGrid.cxx
  chainmailParse.cxx
  chainmailPins.cxx
  chainmailScan.cxx)
target_link_libraries(chainmail PRIVATE
  ChainMail::Deformation
  ChainMail::ImageIO
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::CommonExecutionModel
  VTK::IOXML)
target_compile_options(chainmail PRIVATE ${CHAINMAIL_WARNING_FLAGS})
install(TARGETS chainmail RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# --version prints the project's version.
target_compile_definitions(chainmail PRIVATE "CHAINMAIL_VERSION=\"${PROJECT_VERSION}\"")
