add_executable(bench_kinematics bench_kinematics.cpp)
target_include_directories(bench_kinematics PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_kinematics PRIVATE telewalk_model benchmark::benchmark)
target_compile_definitions(bench_kinematics PRIVATE TELEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
