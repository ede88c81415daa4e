add_subdirectory(chainmail)
