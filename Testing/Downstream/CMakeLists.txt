# Install the project into a scratch prefix, then configure, build and run a separate
# project against it with find_package(ChainMail): the package works as users get it.
if (NOT CHAINMAIL_SANITIZE AND NOT CHAINMAIL_TSAN)
  set(chainmail_downstream_python)
  if (CHAINMAIL_WRAP_PYTHON)
    set(chainmail_downstream_python "-DPYTHON_EXECUTABLE=${Python3_EXECUTABLE}"
      "-DPYTHON_DESTINATION=${CHAINMAIL_PYTHON_DESTINATION}")
  endif ()
  add_test(NAME Downstream.FindPackage
    COMMAND "${CMAKE_COMMAND}"
      "-DBUILD_DIR=${CMAKE_BINARY_DIR}"
      "-DINSTALL_DIR=${CMAKE_CURRENT_BINARY_DIR}/install"
      "-DEXAMPLE_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/Example"
      "-DEXAMPLE_BINARY_DIR=${CMAKE_CURRENT_BINARY_DIR}/example-build"
      "-DGENERATOR=${CMAKE_GENERATOR}"
      ${chainmail_downstream_python}
      -P "${CMAKE_CURRENT_SOURCE_DIR}/RunDownstream.cmake")
  set_tests_properties(Downstream.FindPackage PROPERTIES LABELS "install" TIMEOUT 600)
endif ()
