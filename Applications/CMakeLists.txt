# The command-line tool reads scans, so it needs ChainMail::ImageIO (ITK).
if (CHAINMAIL_ENABLE_IMAGEIO)
  add_subdirectory(chainmail)
endif ()

# The Qt viewer: Qt5 Widgets and VTK's Qt support (Debian: qtbase5-dev, libvtk9-qt-dev).
option(CHAINMAIL_BUILD_VIEWER
  "Build the Qt application ChainMailViewer (needs Qt5 Widgets and VTK::GUISupportQt)" ON)
if (CHAINMAIL_BUILD_VIEWER)
  if (NOT CHAINMAIL_ENABLE_IMAGEIO OR NOT CHAINMAIL_ENABLE_INTERACTION)
    message(STATUS "ChainMailViewer: not built (it needs CHAINMAIL_ENABLE_IMAGEIO and "
      "CHAINMAIL_ENABLE_INTERACTION)")
  else ()
    find_package(Qt5 5.12 QUIET COMPONENTS Widgets Test)
    find_package(VTK 9.1 QUIET OPTIONAL_COMPONENTS GUISupportQt)
    if (Qt5Widgets_FOUND AND TARGET VTK::GUISupportQt)
      add_subdirectory(ChainMailViewer)
    else ()
      message(WARNING "ChainMailViewer: not built: Qt5 Widgets (Debian: qtbase5-dev) or "
        "VTK::GUISupportQt (Debian: libvtk9-qt-dev) was not found. Install them or configure "
        "with -DCHAINMAIL_BUILD_VIEWER=OFF to silence this.")
    endif ()
  endif ()
endif ()
