cmake_minimum_required(VERSION 3.25)
project(segue VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SEGUE_WERROR "Treat warnings as errors" OFF)
option(SEGUE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SEGUE_ASSERTS "Enable SEGUE_ASSERT checks" OFF)
option(SEGUE_TESTS "Build the test suite" ON)
option(SEGUE_BENCHMARKS "Build the benchmarks (needs Google Benchmark and Assimp)" ON)
option(SEGUE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
foreach(opt SEGUE_WERROR SEGUE_SANITIZE SEGUE_ASSERTS SEGUE_TESTS SEGUE_BENCHMARKS SEGUE_FUZZ)
  message(STATUS "segue: ${opt}=${${opt}}")
endforeach()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SegueWarnings)

find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# ---- core library, one target per layer: math <- anim (skeleton, clip) <- io <- sample ----------
function(segue_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${A_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${A_DEPS})
  segue_target_options(${name})
endfunction()

segue_library(segue_math SOURCES src/base/error.cpp src/base/big_buffer.cpp src/math/quat.cpp src/math/euler.cpp)
segue_library(segue_anim SOURCES src/skeleton/channels.cpp src/skeleton/skeleton.cpp src/clip/clip.cpp
                                 src/clip/fk.cpp src/clip/edit.cpp DEPS segue_math)
segue_library(segue_io SOURCES src/io/file.cpp src/io/bvh_reader.cpp src/io/bvh_writer.cpp src/io/motion_bvh.cpp
                               src/io/asf_amc.cpp src/io/motion_asf.cpp src/io/load.cpp DEPS segue_anim Threads::Threads)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
segue_library(segue_retarget SOURCES src/retarget/names.cpp src/retarget/definition.cpp src/retarget/joint_map.cpp
                                     src/retarget/retarget.cpp DEPS segue_io nlohmann_json::nlohmann_json)
target_compile_definitions(segue_retarget PRIVATE SEGUE_SOURCE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
segue_library(segue_graph SOURCES src/graph/features.cpp src/graph/distance.cpp src/graph/transitions.cpp DEPS segue_anim Threads::Threads)
find_package(SQLite3 REQUIRED)
segue_library(segue_archive SOURCES src/archive/catalog.cpp DEPS segue_retarget SQLite::SQLite3)
segue_library(segue_plot SOURCES src/plot/svg_chart.cpp DEPS)
segue_library(segue_database SOURCES src/graph/database.cpp src/graph/plots.cpp DEPS segue_graph segue_retarget SQLite::SQLite3 nlohmann_json::nlohmann_json)
segue_library(segue_sample SOURCES src/sample/locomotion.cpp DEPS segue_io)
segue_library(segue_synth SOURCES src/synth/synthesizer.cpp DEPS segue_database nlohmann_json::nlohmann_json)
add_library(segue::segue INTERFACE IMPORTED)
set_property(TARGET segue::segue PROPERTY INTERFACE_LINK_LIBRARIES segue_sample segue_retarget segue_archive segue_graph segue_database segue_plot segue_synth)

# ---- apps ------------------------------------------------------------------------------------------
add_executable(segue apps/cli/main.cpp apps/cli/progress.cpp apps/cli/db_commands.cpp apps/cli/plot_command.cpp apps/cli/synth_command.cpp apps/cli/mpi_scan.cpp)
target_link_libraries(segue PRIVATE segue::segue CLI11::CLI11 nlohmann_json::nlohmann_json)
segue_target_options(segue)
# Open MPI spreads the motion database's pair scan over ranks (segue build --mpi).
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND AND NOT SEGUE_FUZZ)
  target_link_libraries(segue PRIVATE MPI::MPI_CXX)
  target_compile_definitions(segue PRIVATE SEGUE_WITH_MPI=1)
endif()

if(SEGUE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEGUE_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(SEGUE_FUZZ)
  add_subdirectory(fuzz)
endif()
