add_executable(chainmail chainmail.cxx)
target_link_libraries(chainmail PRIVATE ChainMail::Deformation VTK::IOXML VTK::CommonCore)
target_compile_options(chainmail PRIVATE ${CHAINMAIL_WARNING_FLAGS})
install(TARGETS chainmail RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
