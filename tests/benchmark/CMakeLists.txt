# Tests of rayprobe/benchmark.hpp: matrix registration (one benchmark per cell, counters equal to
# the row's), the converter of Google Benchmark's JSON (round trip, repetitions, malformed input).
# nlohmann/json reads the committed JSON independently of the converter's own reader.

if(TARGET rayprobe_benchmark AND TARGET rayprobe_testbed)
  find_package(nlohmann_json 3 QUIET)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  add_executable(benchmark_tests ${sources})
  target_link_libraries(benchmark_tests PRIVATE rayprobe_catch_main rayprobe::benchmark rayprobe::testbed)
  if(nlohmann_json_FOUND)
    target_link_libraries(benchmark_tests PRIVATE nlohmann_json::nlohmann_json)
    target_compile_definitions(benchmark_tests PRIVATE RAYPROBE_HAVE_NLOHMANN_JSON=1)
  endif()
  target_compile_definitions(benchmark_tests PRIVATE
    RAYPROBE_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    RAYPROBE_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/out)
  target_compile_options(benchmark_tests PRIVATE -Wall -Wextra)
  catch_discover_tests(benchmark_tests TEST_PREFIX "benchmark/" PROPERTIES TIMEOUT 600)
endif()

# The throughput benchmark on a tiny case: every benchmark runs and the summary table has its row
# (objects per second, queries per second for 1 and 2 threads and their ratio).
if(TARGET rayprobe_gbench_throughput)
  add_test(NAME benchmark/throughput_program_runs
    COMMAND rayprobe_gbench_throughput --scenes=tetra:2 --rsa=bvh --runs=1 --resolution=32)
  set_tests_properties(benchmark/throughput_program_runs PROPERTIES TIMEOUT 300
    PASS_REGULAR_EXPRESSION "\\| tetra:2 \\| 16 \\| bvh \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\|"
    FAIL_REGULAR_EXPRESSION "ERROR OCCURRED|error")
  add_test(NAME benchmark/throughput_program_refuses_unknown_scene
    COMMAND rayprobe_gbench_throughput --scenes=nosuch:2)
  set_tests_properties(benchmark/throughput_program_refuses_unknown_scene PROPERTIES
    WILL_FAIL TRUE)
endif()
