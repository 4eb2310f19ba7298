# libFuzzer targets for the inputs a user or an attacker controls (issue 13). A separate project,
# built with clang++ and -fsanitize=fuzzer,address,undefined; Simbody stays out (its headers need
# C++17 and -UNDEBUG). Debian's g++-built libraries (toml++, urdfdom, matio, Ceres, ...) link as they
# are. Build and run: tests/fuzz/run.sh SECONDS (see README, "Input guarantees").
cmake_minimum_required(VERSION 3.25)
project(telewalk_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang++ (-DCMAKE_CXX_COMPILER=clang++)")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(TW ${CMAKE_CURRENT_SOURCE_DIR}/../..)
add_compile_options(-g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
add_link_options(-fsanitize=fuzzer,address,undefined)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(cppzmq REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)

# The loaders' sources, compiled here with the sanitizers (only what each target needs).
add_library(fuzz_io STATIC ${TW}/src/io/config.cpp ${TW}/src/io/operator_link.cpp ${TW}/src/io/curve_auth.cpp ${TW}/src/io/crc32.cpp
                           ${TW}/src/io/robot_protocol.cpp ${TW}/src/io/robot_link.cpp ${TW}/src/io/view_requests.cpp
                           ${TW}/src/io/sha256.cpp)
target_include_directories(fuzz_io PUBLIC ${TW}/src ${TW})
target_link_libraries(fuzz_io PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus fmt::fmt cppzmq)

file(GLOB _model_sources ${TW}/src/model/*.cpp)
add_library(fuzz_model STATIC ${_model_sources})
target_link_libraries(fuzz_model PUBLIC fuzz_io urdfdom::urdfdom_model tinyxml)

file(GLOB _solver_sources ${TW}/solvers/*.cpp ${TW}/solvers/nlp/*.cpp)  # the QP and the NLP interfaces
add_library(fuzz_solvers STATIC ${_solver_sources})
target_include_directories(fuzz_solvers PUBLIC ${TW})
target_link_libraries(fuzz_solvers PUBLIC Eigen3::Eigen PRIVATE Ceres::ceres NLopt::nlopt PkgConfig::IPOPT PkgConfig::MATIO ZLIB::ZLIB)

file(GLOB _control_sources ${TW}/src/trajectory/*.cpp ${TW}/src/estimation/*.cpp ${TW}/src/control/*.cpp
     ${TW}/src/control/*/*.cpp)  # the control layer's rooms (whole_body/)
add_library(fuzz_control STATIC ${_control_sources})
target_link_libraries(fuzz_control PUBLIC fuzz_model fuzz_solvers)

function(fuzz_target name)
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
endfunction()
fuzz_target(robot_loader fuzz_model)
fuzz_target(walk_config fuzz_control)
# The walk config is read against a robot (its derived CoM height, soles and groups): the shipped iCub.
target_compile_definitions(fuzz_walk_config PRIVATE TELEWALK_ICUB_TOML="${TW}/models/icub/robot.toml")
fuzz_target(mat_reader fuzz_solvers)
fuzz_target(link_decoder fuzz_io)
fuzz_target(robot_protocol fuzz_io)
# Issue 23: the plant side of the robot protocol, the view server's request parsing, the log reader of
# view, the campaign file's tables.
fuzz_target(robot_plant fuzz_io)
fuzz_target(view_requests fuzz_io)
add_library(fuzz_view_log_reader STATIC ${TW}/src/apps/view_log.cpp)
target_link_libraries(fuzz_view_log_reader PUBLIC fuzz_model fuzz_solvers PkgConfig::MATIO)
fuzz_target(view_log fuzz_view_log_reader)
target_compile_definitions(fuzz_view_log PRIVATE TELEWALK_ICUB_TOML="${TW}/models/icub/robot.toml")
add_library(fuzz_campaign STATIC ${TW}/src/runtime/campaign_file.cpp)
target_link_libraries(fuzz_campaign PUBLIC fuzz_io fuzz_solvers)
fuzz_target(campaign_file fuzz_campaign)
