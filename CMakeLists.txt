cmake_minimum_required(VERSION 3.25)
project(telewalk VERSION 0.2.0 LANGUAGES CXX)

# Release by default: the controller's timing figures only mean something optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# C++20 everywhere except the translation units that include Simbody (C++17, see telewalk_use_simbody).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(TELEWALK_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TELEWALK_BUILD_TESTS "Build the test suite" ON)
option(TELEWALK_BUILD_BENCH "Build the benchmarks" ON)
option(BUILD_SHARED_LIBS "Build the telewalk libraries as shared libraries" OFF)
if(BUILD_SHARED_LIBS)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(TELEWALK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(TELEWALK_SANITIZE=1)
  # Eigen assumes that malloc is not 16-byte aligned under ASan and then allocates by hand (the block's
  # start stored before it), while the prebuilt libraries linked in (Ceres, built without ASan) allocate
  # with plain malloc: a vector allocated by one and freed by the other read outside its block (the
  # first cli test under ASan found it). ASan's malloc is 16-byte aligned on x86_64 (Eigen asserts it in
  # this Debug build), so one convention for all: plain malloc.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(TelewalkDependencies)
include(TelewalkHelpers)

add_subdirectory(solvers)
add_subdirectory(src)
add_subdirectory(src/apps)
include(TelewalkInstall)

if(TELEWALK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TELEWALK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
