# The command-line tool build/bin/telewalk: one file per command family.
file(GLOB _app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(telewalk ${_app_sources})
target_include_directories(telewalk PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
target_link_libraries(telewalk PRIVATE CLI11::CLI11 fmt::fmt)
foreach(lib telewalk_solvers telewalk_io telewalk_model telewalk_trajectory telewalk_control
            telewalk_teleop telewalk_sim)
  if(TARGET ${lib})
    target_link_libraries(telewalk PRIVATE ${lib})
  endif()
endforeach()
