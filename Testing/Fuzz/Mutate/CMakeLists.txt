# Mutation driver of the scan reader (issue 12), built with the project's compiler: Debian's
# ITK headers refuse Clang, so libFuzzer cannot reach ITK's parsers. A short fixed-seed run is
# a test; longer runs: bin/chainmail_mutate_scan --seconds 3600 Testing/Fuzz/corpus/scan
find_package(ZLIB REQUIRED)
add_executable(chainmail_mutate_scan MutateScan.cxx)
target_link_libraries(chainmail_mutate_scan PRIVATE
  ChainMail::ImageIO
  VTK::CommonCore
  VTK::CommonDataModel
  VTK::CommonExecutionModel
  ZLIB::ZLIB)
target_compile_options(chainmail_mutate_scan PRIVATE ${CHAINMAIL_WARNING_FLAGS})
add_test(NAME Fuzz.MutateScan
  COMMAND chainmail_mutate_scan --runs 3000 --seed 1 --findings ${CMAKE_CURRENT_BINARY_DIR}
    ${PROJECT_SOURCE_DIR}/Testing/Fuzz/corpus/scan)
set_tests_properties(Fuzz.MutateScan PROPERTIES LABELS "imageio;fuzz" TIMEOUT 300)
