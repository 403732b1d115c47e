# A downstream project: what a user of the installed library writes (tests/consumer.sh builds it).
cmake_minimum_required(VERSION 3.25)
project(segue_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(segue 0.1 REQUIRED)
add_executable(segue_consumer main.cpp)
target_link_libraries(segue_consumer PRIVATE segue::segue)
