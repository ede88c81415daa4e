# ChainMail::Interaction tests. The geometry tests do not render (they also run in the
# sanitizer build); the rendering tests compare VTK regression images with
# Testing/Data/Baseline/<TestName>.png and run under Xvfb (label "render").
set(chainmail_baseline_dir "${CMAKE_CURRENT_SOURCE_DIR}/../Data/Baseline")
set(chainmail_render_temp_dir "${CMAKE_BINARY_DIR}/Testing/Temporary")
file(MAKE_DIRECTORY "${chainmail_render_temp_dir}")

add_executable(chainmail_geometry_tests
  ChainMailRenderingTestUtilities.cxx
  TestChainMailGeometryFilter.cxx
  TestChainMailCutGeometry.cxx)
target_link_libraries(chainmail_geometry_tests PRIVATE
  ChainMail::Interaction
  ChainMail::Deformation
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::FiltersCore
  VTK::IOXML
  GTest::gtest_main)
target_compile_definitions(chainmail_geometry_tests PRIVATE
  "CHAINMAIL_DATA_DIR=\"${CMAKE_SOURCE_DIR}/Data\"")
target_compile_options(chainmail_geometry_tests PRIVATE ${CHAINMAIL_WARNING_FLAGS})
gtest_discover_tests(chainmail_geometry_tests
  PROPERTIES LABELS "unit"
  DISCOVERY_TIMEOUT 60)

set(chainmail_render_modules
  VTK::InteractionStyle
  VTK::RenderingFreeType
  VTK::RenderingOpenGL2)
add_executable(chainmail_rendering_tests
  ChainMailRenderingTestUtilities.cxx
  TestChainMailRendering.cxx
  TestChainMailGrabWidget.cxx
  TestChainMailCutRendering.cxx)
target_link_libraries(chainmail_rendering_tests PRIVATE
  ChainMail::Interaction
  ChainMail::Deformation
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::IOXML
  VTK::RenderingCore
  VTK::RenderingAnnotation
  VTK::InteractionWidgets
  VTK::TestingRendering
  ${chainmail_render_modules}
  GTest::gtest_main)
vtk_module_autoinit(TARGETS chainmail_rendering_tests MODULES ${chainmail_render_modules})
target_compile_definitions(chainmail_rendering_tests PRIVATE
  "CHAINMAIL_DATA_DIR=\"${CMAKE_SOURCE_DIR}/Data\""
  "CHAINMAIL_BASELINE_DIR=\"${chainmail_baseline_dir}\""
  "CHAINMAIL_RENDER_TEMP_DIR=\"${chainmail_render_temp_dir}\"")
target_compile_options(chainmail_rendering_tests PRIVATE ${CHAINMAIL_WARNING_FLAGS})
# Listing the tests does not render, so discovery needs no X server.
gtest_discover_tests(chainmail_rendering_tests
  PROPERTIES LABELS "render"
  DISCOVERY_TIMEOUT 60)
