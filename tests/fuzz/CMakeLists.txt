# Fuzz targets (tests/fuzz/fuzz_<name>.cpp, seeds and crash regressions in tests/data/fuzz/<name>/).
# Every compiler builds each target's body against replay_main.cpp as fuzz_<name>_replay, and
# ctest runs it over the committed corpus (seeds and crashes/), so the normal suite, and the
# sanitizer builds, replay every input once. With clang the libFuzzer programs fuzz_<name> are
# built as well; scripts/fuzz.sh configures such a build (build/fuzz) and runs them.

set(RAYPROBE_FUZZ_DATA ${CMAKE_CURRENT_SOURCE_DIR}/../data/fuzz)

function(rayprobe_fuzz_target name)
  add_executable(fuzz_${name}_replay fuzz_${name}.cpp replay_main.cpp)
  target_link_libraries(fuzz_${name}_replay PRIVATE ${ARGN})
  target_compile_options(fuzz_${name}_replay PRIVATE -Wall -Wextra)
  add_test(NAME fuzz/${name}_corpus COMMAND fuzz_${name}_replay ${RAYPROBE_FUZZ_DATA}/${name})
  set_tests_properties(fuzz/${name}_corpus PROPERTIES TIMEOUT 300)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

rayprobe_fuzz_target(recording rayprobe::core)
if(TARGET rayprobe_scene)
  rayprobe_fuzz_target(nff rayprobe::scene)
endif()
if(TARGET rayprobe_gltf)
  rayprobe_fuzz_target(gltf rayprobe::gltf)
endif()
if(TARGET rayprobe_benchmark)
  rayprobe_fuzz_target(benchmark_json rayprobe::benchmark)
endif()

# The tool that wrote the recording seeds (not built by default).
add_executable(fuzz_make_recording_seeds EXCLUDE_FROM_ALL make_recording_seeds.cpp)
target_link_libraries(fuzz_make_recording_seeds PRIVATE rayprobe::core)

# The command line's scene and RSA lists, and RSA specs (the CLI's sources, without its commands).
set(RAYPROBE_CLI_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/cli)
if(TARGET rayprobe_testbed AND EXISTS ${RAYPROBE_CLI_DIR}/run_specs.cpp)
  add_library(rayprobe_fuzz_cli_specs STATIC
    ${RAYPROBE_CLI_DIR}/run_specs.cpp ${RAYPROBE_CLI_DIR}/scene_files.cpp)
  target_link_libraries(rayprobe_fuzz_cli_specs PUBLIC rayprobe::testbed)
  if(TARGET rayprobe_gltf)
    target_link_libraries(rayprobe_fuzz_cli_specs PUBLIC rayprobe::gltf)
    target_compile_definitions(rayprobe_fuzz_cli_specs PRIVATE RAYPROBE_HAVE_GLTF=1)
  endif()
  rayprobe_fuzz_target(spec rayprobe_fuzz_cli_specs)
endif()
