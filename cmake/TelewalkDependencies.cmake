# Every dependency comes from Debian bookworm packages (installed by setup.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(Simbody 3.7 REQUIRED CONFIG)
# MuJoCo 2.2.2 (libmujoco-dev), the second engine (src/sim/mujoco). Found by header and library: the
# package's mujocoConfig.cmake names /usr/include/libqhull_r/, which Debian does not ship, so its
# imported target fails to configure.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(cppzmq REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# Model generator scripts run with Debian's interpreter (stdlib only).
find_program(TELEWALK_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(TELEWALK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(TELEWALK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
