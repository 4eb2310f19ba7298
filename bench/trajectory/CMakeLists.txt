add_executable(bench_trajectory bench_trajectory.cpp)
target_include_directories(bench_trajectory PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_trajectory PRIVATE telewalk_control telewalk_trajectory benchmark::benchmark)
target_compile_definitions(bench_trajectory PRIVATE TELEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
