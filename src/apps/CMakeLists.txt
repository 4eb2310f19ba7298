# The command-line tool build/bin/telewalk: one file per command family, in a library that the
# tests link too; main.cpp only dispatches.
file(GLOB _app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _app_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(telewalk_apps STATIC ${_app_sources})
target_include_directories(telewalk_apps PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
target_link_libraries(telewalk_apps PUBLIC CLI11::CLI11 fmt::fmt)
foreach(lib telewalk_solvers telewalk_io telewalk_model telewalk_trajectory telewalk_control
            telewalk_teleop telewalk_sim)
  if(TARGET ${lib})
    target_link_libraries(telewalk_apps PUBLIC ${lib})
  endif()
endforeach()
add_executable(telewalk main.cpp)
target_link_libraries(telewalk PRIVATE telewalk_apps)
