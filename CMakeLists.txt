cmake_minimum_required(VERSION 3.16)
# C is needed too: Debian's VTK drags in MPI::MPI_C.
project(ChainMail VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

include(GNUInstallDirs)
include(CTest)

option(CHAINMAIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CHAINMAIL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(CHAINMAIL_ENABLE_IMAGEIO "Build ChainMail::ImageIO (needs ITK 5)" ON)
option(CHAINMAIL_ENABLE_INTERACTION "Build ChainMail::Interaction (needs VTK rendering)" ON)
option(CHAINMAIL_TSAN
  "Build with ThreadSanitizer: the Deformation module and its unit tests only (run them with VTK_SMP_BACKEND_IN_USE=STDThread)"
  OFF)
if (CHAINMAIL_TSAN)
  if (CHAINMAIL_SANITIZE)
    message(FATAL_ERROR "CHAINMAIL_TSAN and CHAINMAIL_SANITIZE cannot be combined")
  endif ()
  # TSan only sees what is instrumented: ours. ITK, Qt and rendering stay out to keep it fast.
  set(CHAINMAIL_ENABLE_IMAGEIO OFF CACHE BOOL "" FORCE)
  set(CHAINMAIL_ENABLE_INTERACTION OFF CACHE BOOL "" FORCE)
  set(CHAINMAIL_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif ()
option(CHAINMAIL_FUZZ "Build the libFuzzer fuzzers of Testing/Fuzz (Clang; no other tests)" OFF)
if (CHAINMAIL_FUZZ)
  if (NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CHAINMAIL_FUZZ needs Clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif ()
  # Debian's ITK headers refuse Clang (itk_compiler_detection.h): the scan fuzzer drives the
  # ITK-free header and data checks of ChainMail::ImageIO instead.
  set(CHAINMAIL_ENABLE_IMAGEIO OFF CACHE BOOL "" FORCE)
  set(CHAINMAIL_ENABLE_INTERACTION OFF CACHE BOOL "" FORCE)
  set(CHAINMAIL_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
  # Coverage and sanitizers in our code; the fuzzer executables add libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif ()
# The viewer's application logic (no Qt, no rendering); needs ChainMail::ImageIO.
include(CMakeDependentOption)
cmake_dependent_option(CHAINMAIL_ENABLE_SESSION
  "Build ChainMail::Session (the viewer's logic; needs ChainMail::ImageIO)" ON
  "CHAINMAIL_ENABLE_IMAGEIO" OFF)
set(CHAINMAIL_WARNING_FLAGS -Wall -Wextra)
if (CHAINMAIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif ()

# The VTK modules the installed package needs too (ChainMailConfig.cmake finds them).
set(chainmail_vtk_components CommonCore CommonDataModel CommonExecutionModel CommonMath)
set(chainmail_request ChainMail::Deformation)
if (CHAINMAIL_ENABLE_IMAGEIO)
  list(APPEND chainmail_vtk_components IOCore)
  list(APPEND chainmail_request ChainMail::ImageIO)
endif ()
if (CHAINMAIL_ENABLE_SESSION)
  list(APPEND chainmail_vtk_components IOXML)
  list(APPEND chainmail_request ChainMail::Session)
endif ()
if (CHAINMAIL_ENABLE_INTERACTION)
  list(APPEND chainmail_vtk_components
    RenderingCore RenderingOpenGL2 RenderingAnnotation InteractionStyle InteractionWidgets
    FiltersCore FiltersGeometry FiltersSources RenderingFreeType)
  list(APPEND chainmail_request ChainMail::Interaction)
endif ()
# The Qt viewer (Applications/ChainMailViewer). Qt5 is found here, before VTK, so that the
# Qt5 targets VTK::GUISupportQt links to exist in every directory that uses it.
option(CHAINMAIL_BUILD_VIEWER
  "Build the Qt application ChainMailViewer (needs Qt5 Widgets and VTK::GUISupportQt)" ON)
if (CHAINMAIL_BUILD_VIEWER AND CHAINMAIL_ENABLE_INTERACTION)
  find_package(Qt5 5.12 QUIET COMPONENTS Widgets OpenGL Test)
endif ()
# FiltersExtraction (vtkExtractGrid) is for the unit tests only; it is found here because it
# brings MPI, whose imported targets must be visible from the top directory (VTK::mpi).
find_package(VTK 9.1 REQUIRED COMPONENTS ${chainmail_vtk_components} IOXML IOLegacy
  FiltersExtraction)
if (CHAINMAIL_BUILD_VIEWER AND CHAINMAIL_ENABLE_INTERACTION AND Qt5Widgets_FOUND)
  find_package(VTK 9.1 QUIET OPTIONAL_COMPONENTS GUISupportQt RenderingImage ImagingCore IOImage
    CommonSystem)
endif ()
if (CHAINMAIL_ENABLE_INTERACTION)
  find_package(VTK 9.1 REQUIRED COMPONENTS TestingRendering)
endif ()

# Python wrapping against Debian's python3-vtk9: Debian's own interpreter (an interpreter
# manager's shim earlier on PATH may lack the vtk package), and VTK's Python module.
if (NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the wrapping is built for")
endif ()
find_package(VTK 9.1 QUIET COMPONENTS Python WrappingPythonCore)
# Off in the sanitizer builds: an instrumented module cannot load into Debian's python3 (and
# the TSan and fuzz builds find too few VTK components for VTK's Python, which needs MPI).
set(chainmail_python_default OFF)
if (VTK_Python_FOUND AND VTK_WrappingPythonCore_FOUND AND NOT CHAINMAIL_SANITIZE AND
    NOT CHAINMAIL_TSAN AND NOT CHAINMAIL_FUZZ)
  set(chainmail_python_default ON)
endif ()
option(CHAINMAIL_WRAP_PYTHON "Wrap the ChainMail modules for Python (package chainmail)"
  ${chainmail_python_default})
if (CHAINMAIL_WRAP_PYTHON)
  find_package(VTK 9.1 REQUIRED COMPONENTS Python WrappingPythonCore)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
endif ()

# Header-only, used privately by the tissue table: no target to export.
find_path(NLOHMANN_JSON_INCLUDE_DIR nlohmann/json.hpp REQUIRED)

set(BUILD_SHARED_LIBS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

vtk_module_find_modules(chainmail_module_files "${CMAKE_CURRENT_SOURCE_DIR}/Module")
vtk_module_scan(
  MODULE_FILES      ${chainmail_module_files}
  REQUEST_MODULES   ${chainmail_request}
  PROVIDES_MODULES  chainmail_modules
  ENABLE_TESTS      OFF)
vtk_module_build(
  MODULES             ${chainmail_modules}
  PACKAGE             ChainMail
  INSTALL_EXPORT      ChainMail
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/ChainMail"
  CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/ChainMail"
  VERSION             "${PROJECT_VERSION}"
  ENABLE_WRAPPING     ${CHAINMAIL_WRAP_PYTHON})
if (CHAINMAIL_WRAP_PYTHON)
  add_subdirectory(Wrapping/Python)
endif ()

# The CMake package: find_package(ChainMail) gives ChainMail::Deformation.
include(CMakePackageConfigHelpers)
get_property(chainmail_itk_components GLOBAL PROPERTY CHAINMAIL_ITK_COMPONENTS)
configure_package_config_file(CMake/ChainMailConfig.cmake.in
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/ChainMail/ChainMailConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/ChainMail")
write_basic_package_version_file(
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/ChainMail/ChainMailConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/ChainMail/ChainMailConfig.cmake"
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/ChainMail/ChainMailConfigVersion.cmake"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/ChainMail")

add_subdirectory(Applications)
if (BUILD_TESTING)
  add_subdirectory(Testing)
endif ()
