# The robot side, one static library per layer. Includes point one way:
# apps -> teleop -> control -> estimation / trajectory -> model -> io; sim is a plant behind the robot interface.
# Include root is src/: #include "model/robot_model.hpp".

function(telewalk_layer name)
  cmake_parse_arguments(L "" "" "DEPS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT _sources)
    return()
  endif()
  add_library(telewalk_${name} STATIC ${_sources})
  target_include_directories(telewalk_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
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
endif()
