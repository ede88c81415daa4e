# libFuzzer fuzzers of every parser and of the deformation (issue 12). Build with
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 \
#     -DCHAINMAIL_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
# and run them with Testing/Fuzz/run_fuzzers.sh BUILD_DIR SECONDS.
set(chainmail_cli_sources
  ${PROJECT_SOURCE_DIR}/Applications/chainmail/chainmailFiles.cxx
  ${PROJECT_SOURCE_DIR}/Applications/chainmail/chainmailGrid.cxx
  ${PROJECT_SOURCE_DIR}/Applications/chainmail/chainmailParse.cxx)

function(chainmail_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE
    ${PROJECT_SOURCE_DIR}/Applications/chainmail ${CMAKE_CURRENT_SOURCE_DIR})
  # The CLI's grid reader turns .vti input into a grid through ChainMail::ImageIO, which the
  # fuzz build leaves out: .vti input is then refused, .vts fuzzed as before.
  target_compile_definitions(${name} PRIVATE CHAINMAIL_NO_IMAGEIO)
  target_link_libraries(${name} PRIVATE
    ChainMail::Deformation
    VTK::CommonCore
    VTK::CommonDataModel
    VTK::CommonExecutionModel
    VTK::IOXML)
endfunction()

chainmail_fuzzer(chainmail_fuzz_moves FuzzMoves.cxx ${chainmail_cli_sources})
chainmail_fuzzer(chainmail_fuzz_options FuzzOptions.cxx ${chainmail_cli_sources})
chainmail_fuzzer(chainmail_fuzz_tissue_table FuzzTissueTable.cxx)
chainmail_fuzzer(chainmail_fuzz_grid FuzzGrid.cxx ${chainmail_cli_sources})
chainmail_fuzzer(chainmail_fuzz_deformation FuzzDeformation.cxx)
# Debian's ITK headers do not compile with Clang: the scan fuzzer builds the ITK-free checks
# of ChainMail::ImageIO (headers, geometry, voxel data) from source.
find_package(ZLIB REQUIRED)
chainmail_fuzzer(chainmail_fuzz_scan FuzzScan.cxx
  ${PROJECT_SOURCE_DIR}/Module/ImageIO/vtkChainMailScanChecks.cxx)
target_include_directories(chainmail_fuzz_scan PRIVATE ${PROJECT_SOURCE_DIR}/Module/ImageIO)
target_link_libraries(chainmail_fuzz_scan PRIVATE ZLIB::ZLIB)
