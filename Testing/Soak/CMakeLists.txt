# Soak test (issue 12): random drags with relaxation, walls and a second object, invariants
# after every move, memory not growing. Soak.Short runs in CI; Soak.Long (label "long", 100000
# moves) runs with `ctest -L long`.
add_executable(chainmail_soak_tests TestChainMailSoak.cxx TestChainMailRaces.cxx)
target_include_directories(chainmail_soak_tests PRIVATE ${PROJECT_SOURCE_DIR}/Testing/Fuzz)
target_link_libraries(chainmail_soak_tests PRIVATE
  ChainMail::Deformation
  VTK::CommonCore
  VTK::CommonDataModel
  GTest::gtest_main)
target_compile_options(chainmail_soak_tests PRIVATE ${CHAINMAIL_WARNING_FLAGS})
add_test(NAME Soak.Short COMMAND chainmail_soak_tests --gtest_filter=Soak.*)
set_tests_properties(Soak.Short PROPERTIES LABELS "soak" TIMEOUT 600
  ENVIRONMENT "CHAINMAIL_SOAK_MOVES=300")
add_test(NAME Soak.Long COMMAND chainmail_soak_tests --gtest_filter=Soak.*)
set_tests_properties(Soak.Long PROPERTIES LABELS "soak;long" TIMEOUT 7200
  ENVIRONMENT "CHAINMAIL_SOAK_MOVES=100000")
add_test(NAME Races.RelaxationWithCollidersObstaclesAndWalls
  COMMAND chainmail_soak_tests --gtest_filter=Races.*)
set_tests_properties(Races.RelaxationWithCollidersObstaclesAndWalls PROPERTIES LABELS "unit")
