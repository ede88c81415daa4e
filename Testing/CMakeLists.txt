find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(Unit)
add_subdirectory(CLI)
add_subdirectory(Downstream)
if (CHAINMAIL_BUILD_BENCHMARKS)
  add_subdirectory(Benchmarks)
endif ()
