# tests/ mirrors src/ and solvers/.
find_package(Threads REQUIRED)  # the worker-thread tests (imported targets are directory-scoped)
add_library(telewalk_test_support STATIC support/alloc_counter.cpp support/random_urdf.cpp)
target_include_directories(telewalk_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR})
if(TELEWALK_SANITIZE)
  target_compile_definitions(telewalk_test_support PUBLIC TELEWALK_ALLOC_COUNTER_DISABLED=1)
endif()

foreach(dir support solvers io model sim trajectory estimation control teleop runtime apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# `cmake --build build --target unit_tests` builds only the fast unit tests;
# `--target sanitizer_tests` the unit, alloc and cli tests with the tool (the sanitizer job).
get_property(_unit GLOBAL PROPERTY TELEWALK_UNIT_TESTS)
add_custom_target(unit_tests)
if(_unit)
  add_dependencies(unit_tests ${_unit})
endif()
get_property(_sanitizer GLOBAL PROPERTY TELEWALK_SANITIZER_TESTS)
add_custom_target(sanitizer_tests)
if(_sanitizer)
  add_dependencies(sanitizer_tests ${_sanitizer} telewalk)
endif()
