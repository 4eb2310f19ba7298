add_executable(bench_controller bench_controller.cpp)
target_include_directories(bench_controller PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_controller PRIVATE telewalk_control benchmark::benchmark)
target_compile_definitions(bench_controller PRIVATE TELEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
