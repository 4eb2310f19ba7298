pkg_check_modules(BENCH_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # the bench plays the browser
add_executable(bench_live_view bench_live_view.cpp)
target_include_directories(bench_live_view PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(bench_live_view PRIVATE telewalk_runtime PkgConfig::BENCH_HTTPLIB benchmark::benchmark)
target_compile_definitions(bench_live_view PRIVATE TELEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
