set(classes
  vtkChainMailRecentFiles
  vtkChainMailSession
  vtkChainMailSessionTask
  vtkChainMailUndoHistory)

set(sources
  vtkChainMailSessionFile.cxx
  vtkChainMailSessionTasks.cxx)
set(private_headers
  vtkChainMailSessionInternals.h)

vtk_module_add_module(ChainMail::Session
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_compile_options(ChainMail::Session PRIVATE ${CHAINMAIL_WARNING_FLAGS})
# Session files embed the deformation state zlib-compressed; JSON through nlohmann (private).
find_package(ZLIB REQUIRED)
vtk_module_link(ChainMail::Session PRIVATE ZLIB::ZLIB)
vtk_module_include(ChainMail::Session PRIVATE "${NLOHMANN_JSON_INCLUDE_DIR}")
# Where the shipped tissue tables are: the source tree, then the installed share folder.
vtk_module_definitions(ChainMail::Session PRIVATE
  "CHAINMAIL_SOURCE_DATA_DIR=\"${PROJECT_SOURCE_DIR}/Data\""
  "CHAINMAIL_INSTALL_DATA_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/ChainMail\"")
# The shipped tissue tables (the default dataset's among them), where FindDefaultDataset
# looks in an installed tree.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/Data/tissues"
  DESTINATION "${CMAKE_INSTALL_DATADIR}/ChainMail"
  FILES_MATCHING PATTERN "*.json")
