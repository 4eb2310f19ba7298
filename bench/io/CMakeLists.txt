# Issue 23: the links with and without CURVE (encryption + client authentication) on loopback.
add_executable(bench_link bench_link.cpp)
target_include_directories(bench_link PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_link PRIVATE telewalk_io benchmark::benchmark)
