# A downstream project, as a user writes one: nothing from the ChainMail source tree.
cmake_minimum_required(VERSION 3.16)
project(ChainMailDownstreamExample LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(ChainMail 0.1 REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel)

add_executable(chainmail_downstream_example main.cxx)
target_link_libraries(chainmail_downstream_example PRIVATE ChainMail::Deformation ChainMail::ImageIO)
