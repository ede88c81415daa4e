# The Python package `chainmail`: one extension module per ChainMail module, re-exported by
# the package's __init__.py, so that `from chainmail import vtkChainMailFilter` works.
#
# Installed where Debian's python3 looks for the prefix: lib/python3/dist-packages under /usr,
# lib/python3.X/dist-packages elsewhere (/usr/local is on Debian's default path; another
# prefix needs PYTHONPATH). The extension modules find the ChainMail libraries by RPATH.
if (CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(chainmail_python_default_destination "lib/python3/dist-packages")
else ()
  set(chainmail_python_default_destination
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
endif ()
set(CHAINMAIL_PYTHON_DESTINATION "${chainmail_python_default_destination}" CACHE STRING
  "Where the chainmail Python package is installed, relative to the prefix")
mark_as_advanced(CHAINMAIL_PYTHON_DESTINATION)
set(chainmail_python_destination "${CHAINMAIL_PYTHON_DESTINATION}")
# For the tests: the build tree's package folder goes on PYTHONPATH.
set(CHAINMAIL_PYTHON_BUILD_DIR "${CMAKE_BINARY_DIR}/${chainmail_python_destination}"
  CACHE INTERNAL "The build tree's folder holding the chainmail package")

vtk_module_wrap_python(
  MODULES             ${chainmail_modules}
  TARGET              ChainMail::Python
  WRAPPED_MODULES     chainmail_wrapped_modules
  PYTHON_PACKAGE      "chainmail"
  MODULE_DESTINATION  "${chainmail_python_destination}"
  CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/ChainMail"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  BUILD_STATIC        OFF
  INSTALL_HEADERS     OFF)

set(chainmail_python_imports "")
foreach (module IN LISTS chainmail_wrapped_modules)
  _vtk_module_get_module_property("${module}" PROPERTY "library_name" VARIABLE library_name)
  string(APPEND chainmail_python_imports "from .${library_name} import *\n")
endforeach ()
set(chainmail_init "${CMAKE_BINARY_DIR}/${chainmail_python_destination}/chainmail/__init__.py")
configure_file(chainmail/__init__.py.in "${chainmail_init}" @ONLY)
install(FILES "${chainmail_init}" DESTINATION "${chainmail_python_destination}/chainmail")
