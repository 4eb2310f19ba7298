# The command-line tool build/bin/telewalk: one file per command family, in a library that the
# tests link too; main.cpp only dispatches.
file(GLOB _app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _app_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(telewalk_apps STATIC ${_app_sources})
target_include_directories(telewalk_apps PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
target_link_libraries(telewalk_apps PUBLIC CLI11::CLI11 fmt::fmt)
foreach(lib telewalk_solvers telewalk_io telewalk_model telewalk_trajectory telewalk_control
            telewalk_teleop telewalk_sim telewalk_runtime)
  if(TARGET ${lib})
    target_link_libraries(telewalk_apps PUBLIC ${lib})
  endif()
endforeach()
add_executable(telewalk main.cpp)
target_link_libraries(telewalk PRIVATE telewalk_apps)

# ---- telewalk plot / view (begin) ----
# The view's server (src/io/view_server.cpp) uses cpp-httplib (Debian's compiled library); the
# plot and view commands find their scripts and web page in the source tree baked in here.
target_compile_definitions(telewalk_apps PRIVATE TELEWALK_APPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# ---- telewalk plot / view (end) ----
