# telewalk_use_simbody(<target>): Debian's Simbody 3.7 was built without NDEBUG and some of its
# headers change layout under NDEBUG, so every translation unit that includes them is compiled with
# -UNDEBUG; its headers do not compile as C++20 either, so such targets are C++17. Keep Simbody out
# of headers that the controller includes.
function(telewalk_use_simbody target)
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17)
  target_compile_options(${target} PRIVATE -UNDEBUG)
  target_include_directories(${target} SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
  target_link_libraries(${target} PRIVATE ${Simbody_LIBRARIES})
endfunction()

# telewalk_add_test(NAME n SOURCES ... LIBS ... [LABELS label] [SIMBODY] [SERIAL])
# Builds a GoogleTest executable and registers its tests with ctest under the given label
# (unit: fast, also run under the sanitizers; cli: runs the telewalk binary; slow; alloc: counts heap
# allocations, checked in the normal build; timing: asserts on wall time (real-time processes, paced loops, frame
# rates), always with SERIAL so that no other test shares the two cores; every other test asserts
# only what holds on any load). SERIAL: nothing else runs beside it.
function(telewalk_add_test)
  cmake_parse_arguments(T "SIMBODY;SERIAL" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${T_NAME} PRIVATE TELEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               TELEWALK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(T_SIMBODY)
    telewalk_use_simbody(${T_NAME})
  endif()
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if("unit" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY TELEWALK_UNIT_TESTS ${T_NAME})
  endif()
  # The sanitizer job's tests: unit, alloc (their code paths under ASan; the counts are checked in the
  # normal build, ASan owning malloc) and cli (the tool itself built with the sanitizers).
  if("unit" IN_LIST T_LABELS OR "alloc" IN_LIST T_LABELS OR "cli" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY TELEWALK_SANITIZER_TESTS ${T_NAME})
  endif()
  set(_serial FALSE)
  if(T_SERIAL)
    set(_serial TRUE)  # nothing else runs beside it (a closed loop whose outcome depends on load)
  endif()
  list(LENGTH T_LABELS _n_labels)
  if(_n_labels GREATER 1)
    # gtest_discover_tests writes the properties unquoted: "slow;timing" would become the label slow
    # and a property named timing.
    message(FATAL_ERROR "telewalk_add_test(${T_NAME}): one label per test executable, got ${T_LABELS}")
  endif()
  gtest_discover_tests(${T_NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES LABELS "${T_LABELS}" RUN_SERIAL ${_serial} DISCOVERY_TIMEOUT 60)
endfunction()
