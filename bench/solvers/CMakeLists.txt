add_executable(bench_qp bench_qp.cpp)
target_link_libraries(bench_qp PRIVATE telewalk_solvers benchmark::benchmark)
target_include_directories(bench_qp PRIVATE ${PROJECT_SOURCE_DIR})
