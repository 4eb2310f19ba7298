# Benchmarks (Google Benchmark). Run: build/bin/bench_<name> --benchmark_repetitions=20
#   --benchmark_report_aggregates_only=true  (prints mean, median, stddev, and the p90/p99 counters).
foreach(dir solvers model trajectory control sim runtime io)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
