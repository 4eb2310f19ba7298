# The robot side, one static library per layer. Includes point one way:
# apps -> runtime -> teleop -> control -> estimation / trajectory -> model -> io; sim is a plant behind the robot interface.
# Include root is src/: #include "model/robot_model.hpp".

function(telewalk_layer name)
  cmake_parse_arguments(L "" "" "DEPS" ${ARGN})
  # A layer's rooms (src/control/whole_body/, src/sim/mujoco/, ...) belong to its library.
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*/*.cpp)
  if(NOT _sources)
    return()
  endif()
  add_library(telewalk_${name} ${_sources})  # static, or shared with BUILD_SHARED_LIBS
  add_library(telewalk::${name} ALIAS telewalk_${name})
  set_target_properties(telewalk_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME telewalk_${name})
  # Built from the tree: src/ and the root (for solvers/). Installed: include/telewalk holds the same
  # folders, so "control/walking_controller.hpp" and <telewalk/control/walking_controller.hpp> both work.
  target_include_directories(telewalk_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                     $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                     $<INSTALL_INTERFACE:include/telewalk> $<INSTALL_INTERFACE:include>)
  target_link_libraries(telewalk_${name} PUBLIC Eigen3::Eigen ${L_DEPS})
endfunction()

telewalk_layer(io DEPS tomlplusplus::tomlplusplus fmt::fmt PkgConfig::MATIO cppzmq)
telewalk_layer(model DEPS telewalk_io urdfdom::urdfdom_model tinyxml)
telewalk_layer(trajectory DEPS telewalk_model telewalk_io)
telewalk_layer(estimation DEPS telewalk_model telewalk_io)
telewalk_layer(control DEPS telewalk_estimation telewalk_trajectory telewalk_model telewalk_solvers telewalk_io)
telewalk_layer(teleop DEPS telewalk_io cppzmq)
telewalk_layer(sim DEPS telewalk_model telewalk_io)
if(TARGET telewalk_sim)
  telewalk_use_simbody(telewalk_sim)
  # The MuJoCo robot (issue 25): its C API stays in the .cpp (no public header includes it).
  target_sources(telewalk_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sim/mujoco/mujoco_robot.cpp)
  target_include_directories(telewalk_sim SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(telewalk_sim PRIVATE ${MUJOCO_LIBRARY})
endif()
# The robot-side runtime: scenario runner, teleoperation pipeline, run recorder, deploy bundle. It
# sets the plant and the controller up in one place; the command-line tool only parses and prints.
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)
target_link_libraries(telewalk_io PRIVATE PkgConfig::CPPHTTPLIB Threads::Threads)  # the view server
telewalk_layer(runtime DEPS telewalk_control telewalk_teleop telewalk_sim telewalk_io tomlplusplus::tomlplusplus Threads::Threads)
target_compile_definitions(telewalk_runtime PRIVATE TELEWALK_APPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   TELEWALK_VERSION="${PROJECT_VERSION}")
