# ChainMailViewer: the Qt layer. Its classes are a static library so that the tests in
# Testing/Viewer drive the same window the application shows.
set(CMAKE_AUTOMOC ON)

set(chainmail_viewer_render_modules
  VTK::InteractionStyle
  VTK::RenderingFreeType
  VTK::RenderingOpenGL2)

add_library(ChainMailViewerLib STATIC
  ChainMailViewerOptions.cxx
  ChainMailViewerOptions.h
  ChainMailViewerOutputWindow.cxx
  ChainMailViewerOutputWindow.h
  ChainMailViewerReporter.cxx
  ChainMailViewerReporter.h
  ChainMailMainWindow.cxx
  ChainMailMainWindow.h
  ChainMailObjectView.cxx
  ChainMailObjectView.h
  ChainMailPanels.cxx
  ChainMailPanels.h
  ChainMailSessionGrabRepresentation.cxx
  ChainMailSessionGrabRepresentation.h
  ChainMailSliceView.cxx
  ChainMailSliceView.h
  ChainMailVisibleLabels.cxx
  ChainMailVisibleLabels.h)
target_include_directories(ChainMailViewerLib PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(ChainMailViewerLib PUBLIC
  ChainMail::Deformation
  ChainMail::ImageIO
  ChainMail::Interaction
  ChainMail::Session
  Qt5::Widgets
  VTK::GUISupportQt
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::CommonSystem
  VTK::FiltersSources
  VTK::IOXML
  VTK::IOImage
  VTK::ImagingCore
  VTK::InteractionWidgets
  VTK::RenderingCore
  VTK::RenderingImage
  VTK::RenderingAnnotation
  ${chainmail_viewer_render_modules})
target_compile_options(ChainMailViewerLib PRIVATE ${CHAINMAIL_WARNING_FLAGS})

add_executable(ChainMailViewer ChainMailViewer.cxx)
target_link_libraries(ChainMailViewer PRIVATE ChainMailViewerLib)
target_compile_options(ChainMailViewer PRIVATE ${CHAINMAIL_WARNING_FLAGS})
vtk_module_autoinit(TARGETS ChainMailViewer ChainMailViewerLib
  MODULES ${chainmail_viewer_render_modules})
install(TARGETS ChainMailViewer RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
