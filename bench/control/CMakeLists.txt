add_executable(bench_controller bench_controller.cpp)
target_include_directories(bench_controller PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_controller PRIVATE telewalk_control benchmark::benchmark)
target_compile_definitions(bench_controller PRIVATE TELEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Issue 26: the centroidal MPC's NLP in closed loop (sqp, sqp with one real-time iteration, ipopt).
add_executable(bench_centroidal_mpc bench_centroidal_mpc.cpp)
target_link_libraries(bench_centroidal_mpc PRIVATE telewalk_control benchmark::benchmark)
