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

# The installed Python package, with Debian's python3 and nothing but PYTHONPATH set: the
# extension modules find the ChainMail libraries by their RPATH.
if (PYTHON_EXECUTABLE)
  run("${CMAKE_COMMAND}" -E env --unset=LD_LIBRARY_PATH
    "PYTHONPATH=${INSTALL_DIR}/${PYTHON_DESTINATION}"
    "${PYTHON_EXECUTABLE}" "${EXAMPLE_SOURCE_DIR}/downstream.py" "${INSTALL_DIR}")
  message(STATUS "Installed Python package imported and ran from ${INSTALL_DIR}")
endif ()
