# Programs: the command-line driver (the main job), example integrations, benchmarks. Every
# program reads its arguments with CLI11 (Debian: libcli11-dev).
find_package(CLI11 2 REQUIRED)

# What the programs' command lines share (common/options.hpp; common/spd_options.hpp for the
# programs that run RSAs on SPD scenes).
add_library(rayprobe_example_options INTERFACE)
target_include_directories(rayprobe_example_options INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rayprobe_example_options INTERFACE CLI11::CLI11)

# An instrumented toy renderer: the smallest real use of the core layer.
add_executable(instrument_example instrument_example.cpp)
target_link_libraries(instrument_example PRIVATE rayprobe::core rayprobe_example_options)

if(TARGET rayprobe_benchmark AND RAYPROBE_BUILD_BENCHMARKS)
  # Cost per hook: disabled vs enabled vs a shared atomic counter, as ratios from one run.
  add_executable(bench_hooks bench_hooks.cpp bench_hooks_off.cpp)
  target_link_libraries(bench_hooks PRIVATE rayprobe::benchmark)
endif()

if(TARGET rayprobe_scene AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()

# The SPD testing procedure's invariants beside the SPD Readme's statistics table.
if(TARGET rayprobe_testbed AND RAYPROBE_BUILD_BENCHMARKS)
  add_executable(spd_stats spd_stats.cpp)
  target_link_libraries(spd_stats PRIVATE rayprobe::testbed rayprobe_example_options)
endif()

if(TARGET rayprobe_testbed AND RAYPROBE_BUILD_BENCHMARKS)
  # The ideal RSA's own costs: recording overhead, replay loop overhead, bytes per query.
  add_executable(bench_replay bench_replay.cpp)
  target_link_libraries(bench_replay PRIVATE rayprobe::testbed rayprobe_example_options)
endif()

if(TARGET rayprobe_testbed)
  # The smallest RSA: the query interface implemented by hand and run under the SPD procedure.
  add_executable(minimal_rsa minimal_rsa.cpp)
  target_link_libraries(minimal_rsa PRIVATE rayprobe::testbed rayprobe_example_options)
endif()

# Further programs, each in its own directory with its own CMakeLists.txt: the POV-Ray-style
# tracer, and (RAYPROBE_BUILD_BENCHMARKS) the benchmarks, the estimator study and the
# adversarial-ray check.
set(dirs povray_style path_tracer)
if(RAYPROBE_BUILD_BENCHMARKS)
  list(APPEND dirs benchmarks estimator_study adversarial)
endif()
foreach(dir ${dirs})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
