find_package(Catch2 REQUIRED)
include(Catch)
include(${CMAKE_CURRENT_SOURCE_DIR}/rayprobe_tests.cmake)

add_library(rayprobe_catch_main OBJECT catch_main.cpp)
target_link_libraries(rayprobe_catch_main PUBLIC Catch2::Catch2)

# One test program per layer; each picks up tests/<layer>/test_*.cpp, so adding a test file needs
# no edit here.
function(rayprobe_layer_tests name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources} ${ARGN})
  target_link_libraries(${name} PRIVATE rayprobe_catch_main ${RAYPROBE_TEST_LIBS})
  target_compile_definitions(${name} PRIVATE
    RAYPROBE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    RAYPROBE_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/out)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  rayprobe_discover_tests(${name} "${dir}/")
endfunction()

# core: the standard library only. One translation unit is compiled twice, with the hooks on and
# off, and linked into the same program.
add_library(rayprobe_hooks_on OBJECT core/hooks_tu.cpp)
target_link_libraries(rayprobe_hooks_on PRIVATE rayprobe::core)
target_compile_definitions(rayprobe_hooks_on PRIVATE HOOKS_TU_NAME=hooks_tu_on HOOKS_TU_FORCE=1)
add_library(rayprobe_hooks_off OBJECT core/hooks_tu.cpp)
target_link_libraries(rayprobe_hooks_off PRIVATE rayprobe::core)
target_compile_definitions(rayprobe_hooks_off PRIVATE HOOKS_TU_NAME=hooks_tu_off HOOKS_TU_FORCE=0)

set(RAYPROBE_TEST_LIBS rayprobe::core)
rayprobe_layer_tests(core_tests core $<TARGET_OBJECTS:rayprobe_hooks_on> $<TARGET_OBJECTS:rayprobe_hooks_off>)

# The one-definition-rule trap: a traversal defined inline in a header, compiled in a hooks-off
# file (linked first, so the linker keeps its copy) and a hooks-on file that measures through the
# probe. The protocol must refuse the counted run, naming the likely cause.
add_executable(rayprobe_odr_trap core/odr/hooks_off.cpp core/odr/main.cpp)
target_link_libraries(rayprobe_odr_trap PRIVATE rayprobe::core)
target_compile_options(rayprobe_odr_trap PRIVATE -Wall -Wextra -Werror)
rayprobe_program_test(core/probe_refuses_a_traversal_compiled_hooks_on_and_off PROGRAM $<TARGET_FILE:rayprobe_odr_trap>
  EXIT 1 STDERR "counted no traversal step and no intersection test: .*one definition rule")

# Core must still compile without exceptions (errors abort with their message).
add_executable(rayprobe_noexcept core/noexcept_main.cpp)
target_link_libraries(rayprobe_noexcept PRIVATE rayprobe::core)
target_compile_options(rayprobe_noexcept PRIVATE -fno-exceptions)
add_test(NAME core/compiles_without_exceptions COMMAND rayprobe_noexcept)
add_test(NAME core/aborts_without_exceptions
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:rayprobe_noexcept> -DARGS=--raise
    "-DEXPECT=\\[rayprobe.test\\] in.nff:3:4: expected a number"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/core/expect_failure.cmake)

if(TARGET rayprobe_scene)
  set(RAYPROBE_TEST_LIBS rayprobe::scene)
  rayprobe_layer_tests(scene_tests scene)
endif()
if(TARGET rayprobe_testbed)
  set(RAYPROBE_TEST_LIBS rayprobe::testbed)
  rayprobe_layer_tests(testbed_tests testbed)
endif()
# The examples a user starts from run and print what they claim.
if(TARGET minimal_rsa)
  rayprobe_program_test(examples/minimal_rsa PROGRAM $<TARGET_FILE:minimal_rsa> ARGS tetra:2 EXIT 0
    STDOUT "tetra:2 with box-and-list: primary 16641/4258 shadow 4100/0 tir 0\\nNRAYS 20741, rITM 52.30, steps per query 0.67")
endif()
# A mistake on a program's command line: exit 2 and a message naming the option.
if(TARGET minimal_rsa)
  rayprobe_program_test(examples/minimal_rsa_refuses_a_bad_size PROGRAM $<TARGET_FILE:minimal_rsa>
    ARGS tetra:x EXIT 2
    STDERR "minimal_rsa: scene: .*the size 'x' of 'tetra:x' is not a whole number from 1 to 12")
endif()
if(TARGET bench_replay)
  rayprobe_program_test(examples/bench_replay_refuses_a_resolution_not_a_number
    PROGRAM $<TARGET_FILE:bench_replay> ARGS --res 12x tetra:1 EXIT 2
    STDERR "bench_replay: --res: .*12x.*Usage: bench_replay")
endif()
if(TARGET instrument_example)
  rayprobe_program_test(examples/instrument_example_refuses_an_unknown_format
    PROGRAM $<TARGET_FILE:instrument_example> ARGS --format xml EXIT 2
    STDERR "instrument_example: --format: xml not in .text,markdown,csv,json,latex")
  rayprobe_program_test(examples/instrument_example PROGRAM $<TARGET_FILE:instrument_example>
    ARGS --size 2 --format csv EXIT 0
    STDOUT "scene,rsa,N,NG,NE,NEE,NER,rITM,NTS,NETS,NEETS,TB,TR,YAPP,YRAT,YRUN,NRAYS,rSI,TMIN_RSA,TAPP,[^\\n]*,flags,notes\\ncarpet:2,clusters:8x8,576,1,64,0,576,9,1.5,0.5,0,")
endif()
# The hobby path tracer: the instrumented build with the probe off renders the image the plain
# one (its source without the instrumentation) does; measured, it prints its row with the census
# of its BVH; docs/probe.md shows its instrumentation as it is.
if(TARGET path_tracer)
  add_test(NAME examples/path_tracer_renders_as_before_instrumenting
    COMMAND ${CMAKE_COMMAND} -DA=$<TARGET_FILE:path_tracer_plain> -DB=$<TARGET_FILE:path_tracer>
      "-DARGS=--width;64;--height;36;--spp;2;--hash" -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/same_stdout.cmake)
  rayprobe_program_test(examples/path_tracer PROGRAM $<TARGET_FILE:path_tracer>
    ARGS --width 48 --height 27 --spp 2 --repeats 3 --format csv EXIT 0
    STDOUT "flags,notes\nrandom spheres:22,bvh_node,488,255,256,0,488,[0-9.]+,[0-9.]+,[0-9.]+,0,")
  rayprobe_program_test(examples/path_tracer_refuses_a_width_out_of_range
    PROGRAM $<TARGET_FILE:path_tracer> ARGS --width 0 EXIT 2 STDERR "--width: Value 0 not in range 1 to 8192")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/out/instrumentation)
  add_test(NAME examples/path_tracer_instrumentation_shown_in_docs
    COMMAND ${CMAKE_COMMAND} -DPLAIN=${PROJECT_BINARY_DIR}/examples/path_tracer/plain/tracer.hpp
      -DINSTRUMENTED=${PROJECT_SOURCE_DIR}/examples/path_tracer/tracer.hpp -DDOC=${PROJECT_SOURCE_DIR}/docs/probe.md
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out/instrumentation -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/instrumentation_diff.cmake)
endif()
# The SPD testing procedure against the statistics table of the SPD's Readme
# (tests/data/spd_readme_stats.txt): every column within 0.5% on each of its scenes, at the paper
# sizes and 512 x 512 pixels, through the BVH on two threads (spd_stats exits 1 otherwise; about
# 5 s).
if(TARGET spd_stats)
  rayprobe_program_test(examples/spd_stats_matches_readme PROGRAM $<TARGET_FILE:spd_stats>
    ARGS --rsa bvh --threads 2 --reference ${PROJECT_SOURCE_DIR}/tests/data/spd_readme_stats.txt
    EXIT 0 TIMEOUT 300
    STDOUT "balls:4 .*gears:4 .*mount:6 .*rings:7 .*teapot:12 .*tetra:6 .*tree:11 .*largest relative difference: [0-9.]+% .target 0\\.5%.")
endif()
if(TARGET rayprobe_gltf)
  set(RAYPROBE_TEST_LIBS rayprobe::gltf)
  rayprobe_layer_tests(gltf_tests gltf)
endif()

# The consumer test: a tiny outside project uses rayprobe by add_subdirectory and by find_package
# against an install.
option(RAYPROBE_CONSUMER_TEST "Test that an outside project can use rayprobe (configures it anew)" ON)
if(RAYPROBE_CONSUMER_TEST)
add_test(NAME consumer/add_subdirectory_and_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DCMAKE_GENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer/add_subdirectory_and_find_package PROPERTIES TIMEOUT 600)
endif()

# The layers (tests/layers/check_layers.py): each header compiles on its own and includes only
# headers of its layer, of the layers below it and of the libraries that layer may use; no file
# includes another folder's detail header. The sanitizer builds leave it out (it compiles no test
# program, so they would only repeat it).
option(RAYPROBE_LAYER_TEST "Check that each layer's headers compile with only the layers below it" ON)
if(RAYPROBE_LAYER_TEST)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    foreach(layer probe method scene testbed benchmark embree povray detail)
      add_test(NAME layers/${layer}
        COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.py
          --root ${PROJECT_SOURCE_DIR} --cxx ${CMAKE_CXX_COMPILER} --layer ${layer} --jobs 1)
      set_tests_properties(layers/${layer} PROPERTIES TIMEOUT 600)
    endforeach()
  elseif(RAYPROBE_REQUIRE_ALL)
    message(FATAL_ERROR "the layer tests need python3 (Debian: python3)")
  endif()
endif()

# Tests of the command-line driver (they run the built program).
if(TARGET rayprobe_cli AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()

# Tests of the Embree adapter (when Embree 3 is found).
if(TARGET rayprobe_embree)
  add_subdirectory(embree)
endif()

# Further test directories, each with its own CMakeLists.txt (fuzz targets, benchmark and POV-Ray
# adapter tests, ThreadSanitizer selection).
foreach(dir fuzz benchmark povray)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The Catch2 programs and their prefixes, for scripts/check_test_count.py.
rayprobe_write_catch_programs()
