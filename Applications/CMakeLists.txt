# The command-line tool reads scans, so it needs ChainMail::ImageIO (ITK).
if (CHAINMAIL_ENABLE_IMAGEIO)
  add_subdirectory(chainmail)
endif ()
