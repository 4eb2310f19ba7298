add_executable(bench_plant bench_plant.cpp)
target_include_directories(bench_plant PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_plant PRIVATE telewalk_sim telewalk_model benchmark::benchmark)
target_compile_definitions(bench_plant PRIVATE TELEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
