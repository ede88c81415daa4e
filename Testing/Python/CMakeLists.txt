# The Python package from the build tree: Debian's python3 (pinned as Python3_EXECUTABLE)
# with the build tree's package folder on PYTHONPATH.
set(chainmail_python_env "PYTHONPATH=${CHAINMAIL_PYTHON_BUILD_DIR}")
add_test(NAME Python.FilterClosedForm
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestChainMailPythonFilter.py")
set(chainmail_python_tests Python.FilterClosedForm)
if (CHAINMAIL_ENABLE_IMAGEIO)
  add_test(NAME Python.ScanDragResample
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestChainMailPythonScan.py"
      "${CMAKE_CURRENT_BINARY_DIR}/scan")
  list(APPEND chainmail_python_tests Python.ScanDragResample)
endif ()
set_tests_properties(${chainmail_python_tests} PROPERTIES
  ENVIRONMENT "${chainmail_python_env}"
  LABELS "python"
  TIMEOUT 120)

# The README's example on the MR head of insighttoolkit5-examples (.ci/install-deps.sh).
set(chainmail_mr_data "/usr/share/doc/insighttoolkit5-examples/examples/Data")
if (CHAINMAIL_ENABLE_IMAGEIO AND EXISTS "${chainmail_mr_data}/KmeansTest_T1UCharRaw.nii.gz")
  add_test(NAME Python.ReadmeExample
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/ExampleDeformScan.py"
      "${chainmail_mr_data}")
  set_tests_properties(Python.ReadmeExample PROPERTIES
    ENVIRONMENT "${chainmail_python_env}" LABELS "python" TIMEOUT 120)
endif ()
