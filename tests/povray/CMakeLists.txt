# Tests of the POV-Ray adapter through the POV-Ray-style tracer (examples/povray_style). One
# translation unit (tracer_off.cpp) is compiled with the hooks off and linked into the same program.
if(TARGET rayprobe_povray AND TARGET rayprobe_testbed)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  add_executable(povray_tests ${sources} tracer_off.cpp $<TARGET_OBJECTS:rayprobe_catch_main>)
  target_link_libraries(povray_tests PRIVATE rayprobe::povray rayprobe_testbed Catch2::Catch2)
  target_include_directories(povray_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples/povray_style)
  target_compile_definitions(povray_tests PRIVATE RAYPROBE_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/out)
  target_compile_options(povray_tests PRIVATE -Wall -Wextra)
  rayprobe_discover_tests(povray_tests "povray/")
endif()

# `rayprobe measure` on the POV-Ray-style tracer, one process per run: the same S and D figures
# as the tracer's in-process counted run; a divergent replay, a failing run and a run that writes
# no report are refused with an error naming the run, and leave no output file.
if(TARGET rayprobe_cli AND TARGET rayprobe_povray_style)
  set(cli $<TARGET_FILE:rayprobe_cli>)
  set(tracer $<TARGET_FILE:rayprobe_povray_style>)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/out)
  set(wrapper ${CMAKE_CURRENT_SOURCE_DIR}/phase_wrapper.sh)
  set(quick measure --estimator per-call --repeats 1 --warmup 0)
  add_test(NAME povray/measure_counts
    COMMAND ${CMAKE_COMMAND} -DCLI=${cli} -DTRACER=${tracer} "-DARGS=--scene|tetra:2|--res|24" -DOUT=${out}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/measure_counts.cmake)
  set_tests_properties(povray/measure_counts PROPERTIES TIMEOUT 120)
  # Its queries point into the render (set_retimable(false)): no batch re-timing after it.
  rayprobe_program_test(povray/measure_batch_refused PROGRAM ${cli} EXIT 1
    ARGS measure --repeats 1 --warmup 0 -- ${tracer} --scene tetra:1 --res 16
    STDERR "no batch re-timing.*use --estimator per-call")
  rayprobe_program_test(povray/measure_divergent_replay PROGRAM ${cli} EXIT 1
    ARGS ${quick} --json ${out}/divergent.json -- ${wrapper} diverge ${tracer} --scene balls:1 --res 24
    STDERR "checked replay .*RAYPROBE_PHASE=replay.*recorded fingerprint [0-9a-f]+, replayed [0-9a-f]+"
    REMOVE ${out}/divergent.json NO_MATCH ${out}/divergent.json*)
  rayprobe_program_test(povray/measure_failing_run PROGRAM ${cli} EXIT 1
    ARGS ${quick} --json ${out}/failing.json -- ${wrapper} fail ${tracer} --scene balls:1 --res 16
    STDERR "timed run 1 .*RAYPROBE_PHASE=time.: exited with status 3.*failing the timed run"
    REMOVE ${out}/failing.json NO_MATCH ${out}/failing.json*)
  rayprobe_program_test(povray/measure_no_report PROGRAM ${cli} EXIT 1
    ARGS ${quick} -- ${wrapper} silent ${tracer} --scene balls:1 --res 16
    STDERR "timed run 1 .*wrote no report")
  rayprobe_program_test(povray/measure_no_command PROGRAM ${cli} EXIT 2 ARGS measure --repeats 2
    STDERR "no command to measure")
  # SIGTERM during a run: the tracer is stopped, the temporary directory removed, and the program
  # ends by the signal.
  find_program(RAYPROBE_POVRAY_SH sh)
  if(RAYPROBE_POVRAY_SH)
    add_test(NAME povray/measure_interrupted_leaves_nothing
      COMMAND ${RAYPROBE_POVRAY_SH} ${CMAKE_CURRENT_SOURCE_DIR}/measure_interrupt.sh ${cli} ${tracer}
        ${out}/interrupt-tmp)
    set_tests_properties(povray/measure_interrupted_leaves_nothing PROPERTIES TIMEOUT 120)
  endif()
endif()
