function (run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if (result)
    message(FATAL_ERROR "Failed (${result}): ${ARGN}\n${out}")
  endif ()
endfunction ()

file(REMOVE_RECURSE "${INSTALL_DIR}" "${EXAMPLE_BINARY_DIR}")
run("${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${INSTALL_DIR}")
run("${CMAKE_COMMAND}" -S "${EXAMPLE_SOURCE_DIR}" -B "${EXAMPLE_BINARY_DIR}" -G "${GENERATOR}"
  "-DCMAKE_PREFIX_PATH=${INSTALL_DIR}" -DCMAKE_BUILD_TYPE=Release)
run("${CMAKE_COMMAND}" --build "${EXAMPLE_BINARY_DIR}")
run("${EXAMPLE_BINARY_DIR}/chainmail_downstream_example")
message(STATUS "Downstream example built against ${INSTALL_DIR} and ran")
