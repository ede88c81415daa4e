# The command-line tool reads scans, so it needs ChainMail::ImageIO (ITK).
if (CHAINMAIL_ENABLE_IMAGEIO)
  add_subdirectory(chainmail)
endif ()

# The Qt viewer: Qt5 Widgets and VTK's Qt support (Debian: qtbase5-dev, libvtk9-qt-dev),
# found by the top-level CMakeLists.txt.
if (CHAINMAIL_BUILD_VIEWER)
  if (NOT CHAINMAIL_ENABLE_IMAGEIO OR NOT CHAINMAIL_ENABLE_INTERACTION)
    message(STATUS "ChainMailViewer: not built (it needs CHAINMAIL_ENABLE_IMAGEIO and "
      "CHAINMAIL_ENABLE_INTERACTION)")
  elseif (NOT TARGET ChainMail::Session)
    message(STATUS "ChainMailViewer: not built (it needs CHAINMAIL_ENABLE_SESSION)")
  else ()
    if (Qt5Widgets_FOUND AND TARGET VTK::GUISupportQt AND TARGET VTK::RenderingImage)
      add_subdirectory(ChainMailViewer)
    else ()
      message(WARNING "ChainMailViewer: not built: Qt5 Widgets (Debian: qtbase5-dev) or "
        "VTK::GUISupportQt (Debian: libvtk9-qt-dev) was not found. Install them or configure "
        "with -DCHAINMAIL_BUILD_VIEWER=OFF to silence this.")
    endif ()
  endif ()
endif ()
