# Tests of rayprobe/benchmark/benchmark.hpp: matrix registration (one benchmark per cell, counters equal to
# the row's), the converter of Google Benchmark's JSON (round trip, repetitions, malformed input).
# The committed JSON is also read with nlohmann/json directly (the benchmark layer's reader, not
# through the converter).

if(TARGET rayprobe_benchmark AND TARGET rayprobe_testbed)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  add_executable(benchmark_tests ${sources})
  target_link_libraries(benchmark_tests PRIVATE rayprobe_catch_main rayprobe::benchmark rayprobe::testbed)
  target_compile_definitions(benchmark_tests PRIVATE RAYPROBE_HAVE_NLOHMANN_JSON=1)
  target_compile_definitions(benchmark_tests PRIVATE
    RAYPROBE_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    RAYPROBE_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/out)
  target_compile_options(benchmark_tests PRIVATE -Wall -Wextra)
  rayprobe_discover_tests(benchmark_tests "benchmark/")
endif()

# The throughput benchmark on a tiny case: every benchmark runs and the summary table has its row
# (objects per second, queries per second for 1 and 2 threads and their ratio).
if(TARGET rayprobe_gbench_throughput)
  rayprobe_program_test(benchmark/throughput_program_runs
    PROGRAM $<TARGET_FILE:rayprobe_gbench_throughput> EXIT 0 TIMEOUT 300
    ARGS --scenes=tetra:2 --rsa=bvh --runs=1 --resolution=32
    STDOUT "\\| tetra:2 \\| 16 \\| bvh \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\|")
  set_tests_properties(benchmark/throughput_program_runs PROPERTIES
    FAIL_REGULAR_EXPRESSION "ERROR OCCURRED|error")
  rayprobe_program_test(benchmark/throughput_program_refuses_unknown_scene
    PROGRAM $<TARGET_FILE:rayprobe_gbench_throughput> EXIT 2 ARGS --scenes=nosuch:2
    STDERR "rayprobe_gbench_throughput: --scenes: .*unknown SPD scene 'nosuch'.*Usage: rayprobe_gbench_throughput")
endif()
