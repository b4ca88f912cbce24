# Tests of the rayprobe program: each runs the built program through run_cli.cmake, which checks
# the exit code (0 success, 1 error, 2 command-line mistake), the output and the files written.

set(cli_out ${CMAKE_CURRENT_BINARY_DIR}/out)
file(MAKE_DIRECTORY ${cli_out})

# rayprobe_cli_test(<name> EXIT <code> ARGS <arg>... [STDOUT <regex>] [STDERR <regex>]
#                   [REMOVE <file>] [FILE_EXISTS <file>] [FILE_REGEX <regex>] [NO_MATCH <glob>]
#                   [SETUP <fixture>] [REQUIRES <fixture>] [THREADS])
# registers cli/<name> through rayprobe_program_test (tests/rayprobe_tests.cmake: regexes without
# ";"). THREADS marks a run that starts threads, with the label "threads": `rayprobe run` of two
# or more RSAs with --order turns (the default) runs each experiment, and the scene's ideal RSA,
# on a thread of its own, and --threads 2 runs the testing procedure on two.
function(rayprobe_cli_test name)
  set(keys EXIT STDOUT STDERR REMOVE FILE_EXISTS FILE_REGEX NO_MATCH SETUP REQUIRES)
  cmake_parse_arguments(T "THREADS" "${keys}" "ARGS" ${ARGN})
  # Arguments of no keyword (the tail of a regex with ";") go on first, where
  # rayprobe_program_test refuses them.
  set(forward ${T_UNPARSED_ARGUMENTS})
  foreach(key ${keys})
    if(DEFINED T_${key})
      list(APPEND forward ${key} "${T_${key}}")
    endif()
  endforeach()
  if(T_THREADS)
    list(APPEND forward LABELS threads)
  endif()
  rayprobe_program_test(cli/${name} PROGRAM $<TARGET_FILE:rayprobe_cli> ${forward} ARGS ${T_ARGS})
endfunction()

# ---- the subcommand framework -------------------------------------------------------------------
rayprobe_cli_test(help EXIT 0 ARGS --help STDOUT "usage: rayprobe <command>.*scene")
rayprobe_cli_test(no_command EXIT 2 STDERR "usage: rayprobe")
rayprobe_cli_test(unknown_command EXIT 2 ARGS frobnicate
  STDERR "unknown command 'frobnicate'.*usage: rayprobe")
rayprobe_cli_test(scene_help EXIT 0 ARGS scene --help
  STDOUT "usage: rayprobe scene NAME.*--format.*--info")
rayprobe_cli_test(unknown_option EXIT 2 ARGS scene tetra --bogus -o ${cli_out}/bogus.nff
  STDERR "argument was not expected: --bogus.*usage: rayprobe scene")
rayprobe_cli_test(missing_value EXIT 2 ARGS scene tetra --size
  STDERR "--size: 1 required S missing.*usage: rayprobe scene")
rayprobe_cli_test(non_numeric_value EXIT 2 ARGS scene tetra --size four -o ${cli_out}/four.nff
  STDERR "Could not convert: --size = four.*usage: rayprobe scene")
rayprobe_cli_test(missing_output EXIT 2 ARGS scene tetra --size 2 STDERR "missing -o FILE")

# ---- rayprobe scene -----------------------------------------------------------------------------
rayprobe_cli_test(scene_tetra_nff EXIT 0 ARGS scene tetra --size 2 -o ${cli_out}/tetra2.nff
  REMOVE ${cli_out}/tetra2.nff FILE_EXISTS ${cli_out}/tetra2.nff FILE_REGEX "^b [^\\n]*\\nv\\n"
  NO_MATCH "${cli_out}/tetra2.nff.part*" SETUP cli_tetra2)
rayprobe_cli_test(scene_info_nff EXIT 0 ARGS scene --info ${cli_out}/tetra2.nff
  STDOUT "objects: 16\\n  polygon: 16\\n.*bounding box: .*lights: 1\\n.*view: from .*materials: 1\\n"
  REQUIRES cli_tetra2)
# --time: generation, writing and loading times with the peak memory, on standard error
rayprobe_cli_test(scene_time EXIT 0 ARGS scene tetra --size 2 --time -o ${cli_out}/tetra2t.nff
  REMOVE ${cli_out}/tetra2t.nff FILE_EXISTS ${cli_out}/tetra2t.nff
  STDERR "generated tetra:2, 16 objects, in [0-9.]+ s .peak memory [0-9.]+ MiB.\nwrote nff to .*tetra2t.nff in [0-9.]+ s"
  SETUP cli_tetra2t)
rayprobe_cli_test(scene_info_time EXIT 0 ARGS scene --info ${cli_out}/tetra2t.nff --time
  STDOUT "objects: 16\n" STDERR "loaded .*tetra2t.nff, 16 objects, in [0-9.]+ s .peak memory"
  REQUIRES cli_tetra2t)
# --size=S and -oFILE spellings; the same scene
rayprobe_cli_test(scene_attached_values EXIT 0 ARGS scene tetra --size=2 -o${cli_out}/tetra2b.nff
  REMOVE ${cli_out}/tetra2b.nff FILE_EXISTS ${cli_out}/tetra2b.nff)
rayprobe_cli_test(scene_unknown_name EXIT 2 ARGS scene nosuch -o ${cli_out}/nosuch.nff
  STDERR "unknown scene 'nosuch'. valid scenes: balls, gears,.*tetra, tree"
  NO_MATCH "${cli_out}/nosuch.nff*")
rayprobe_cli_test(scene_bad_size EXIT 1 ARGS scene tetra --size 0 -o ${cli_out}/tetra0.nff
  STDERR "size 0" NO_MATCH "${cli_out}/tetra0.nff*")
rayprobe_cli_test(scene_unwritable EXIT 1 ARGS scene tetra --size 1 -o ${cli_out}/no/such/dir/t.nff
  STDERR "no/such/dir/t.nff: cannot create output file")
rayprobe_cli_test(info_missing_file EXIT 1 ARGS scene --info ${cli_out}/missing.nff
  STDERR "missing.nff")
rayprobe_cli_test(scene_tetra_pov EXIT 0
  ARGS scene tetra --size 2 --format pov -o ${cli_out}/tetra2.txt
  REMOVE ${cli_out}/tetra2.txt FILE_EXISTS ${cli_out}/tetra2.txt
  FILE_REGEX "#version 3.7..*camera.*light_source.*triangle")
rayprobe_cli_test(scene_unknown_format EXIT 2 ARGS scene tetra --format obj -o ${cli_out}/t.obj
  STDERR "--format: obj not in .nff,pov.")
if(TARGET rayprobe_gltf)
  rayprobe_cli_test(scene_info_gltf EXIT 0 ARGS scene --info ${PROJECT_SOURCE_DIR}/tests/data/gltf/Box.gltf
    STDOUT "\\(glTF\\)\\nobjects: 12\\n  patch: 12\\nbounding box: \\(-0.5, -0.5, -0.5\\) to \\(0.5, 0.5, 0.5\\)")
  rayprobe_cli_test(info_malformed_gltf EXIT 1 ARGS scene --info ${PROJECT_SOURCE_DIR}/tests/data/gltf/not_json.gltf
    STDERR "\\[rayprobe.gltf\\] .*not_json.gltf:1:[0-9]+: ")
endif()
# the format follows the output file's extension; '-' writes to standard output
rayprobe_cli_test(scene_pov_by_extension EXIT 0 ARGS scene tetra --size 1 -o ${cli_out}/tetra1.pov
  REMOVE ${cli_out}/tetra1.pov FILE_EXISTS ${cli_out}/tetra1.pov FILE_REGEX "#version 3.7.")
rayprobe_cli_test(scene_stdout EXIT 0 ARGS scene tetra --size 1 -o - STDOUT "^b [^\\n]*\\nv\\n")
rayprobe_cli_test(info_with_other_options EXIT 2 ARGS scene tetra --info ${cli_out}/tetra2.nff
  STDERR "--info takes only the file to describe")

# ---- the command line's options (CLI11) -----------------------------------------------------------
find_package(CLI11 2 REQUIRED)
add_executable(cli_args_tests test_options.cpp ${PROJECT_SOURCE_DIR}/examples/cli/options.cpp
  ${PROJECT_SOURCE_DIR}/examples/cli/atomic_output.cpp)
target_include_directories(cli_args_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples/cli)
target_link_libraries(cli_args_tests PRIVATE rayprobe_catch_main rayprobe::testbed CLI11::CLI11)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(cli_args_tests PRIVATE -Wall -Wextra)
endif()
rayprobe_discover_tests(cli_args_tests "cli/")

# ---- an interrupted run leaves nothing behind (POSIX shell) ---------------------------------------
find_program(RAYPROBE_SH sh)
if(RAYPROBE_SH AND UNIX)
  add_test(NAME cli/scene_interrupted_leaves_nothing
    COMMAND ${RAYPROBE_SH} ${CMAKE_CURRENT_SOURCE_DIR}/interrupt.sh $<TARGET_FILE:rayprobe_cli>
      ${cli_out}/interrupted.nff)
  set_tests_properties(cli/scene_interrupted_leaves_nothing PROPERTIES TIMEOUT 300)
endif()

# ---- rayprobe run and rayprobe compare ----------------------------------------------------------
rayprobe_cli_test(run_small EXIT 0 THREADS
  ARGS run --scenes tetra:1,balls:1 --rsa bvh,naive --repeats 2 --resolution 16 --json ${cli_out}/run.json
       --csv ${cli_out}/run.csv --image ${cli_out}/run-images
  STDOUT "Minimum test output: bvh.*scene +N +NG +NE +NEE +NER +rITM .*YAPP +YRAT +YRUN +NRAYS +rSI.*tetra:1 .*Average.*Minimum test output: naive.*Invariants of the testing procedure.*tetra:1 +289 "
  REMOVE ${cli_out}/run.json FILE_EXISTS ${cli_out}/run.json
  FILE_REGEX "\"scene\": \"balls:1\".*\"rsa\": \"naive\".*\"YRUN\": [0-9].*\"YRUN_estimator\": \"batch\".*\"invariants\": .*\"primary\": .*\"issued\": 289"
  SETUP cli_run_json)
# The performance model: each scene predicted from the others, in the text and in the JSON.
rayprobe_cli_test(run_model EXIT 0
  ARGS run --scenes tetra:1,balls:1,gears:1 --rsa bvh --repeats 2 --resolution 16 --json ${cli_out}/model.json
  STDOUT "Performance model .* of bvh.*: TR .* TAPP = T_IT as measured \\+ steps × [0-9.]+ ns.*tetra:1 .*balls:1 .*gears:1 .*each scene predicted with the costs fitted on the other scenes: rms error [0-9.]+%.*terms tried"
  REMOVE ${cli_out}/model.json FILE_EXISTS ${cli_out}/model.json
  FILE_REGEX "\"performance_model\": .[ \n]*{[ \n]*\"rsa\": \"bvh[^\n]*\n[^}]*\"terms\": .[ \n]*\"steps\"[^}]*\"scenes\": .[ \n]*{[ \n]*\"scene\": \"tetra:1\",[ \n]*\"measured\": [0-9]")
rayprobe_cli_test(run_unknown_scene EXIT 2 ARGS run --scenes nosuch:2 STDERR "--scenes: unknown SPD scene 'nosuch'")
rayprobe_cli_test(run_unknown_rsa EXIT 1 ARGS run --scenes tetra:1 --rsa octree --resolution 8 --repeats 1
  STDERR "\\[rayprobe.rsa\\].*octree")
rayprobe_cli_test(run_bad_estimator EXIT 2 ARGS run --scenes tetra:1 --estimator guess
  STDERR "--estimator: unknown estimator 'guess' .expected batch, per-call, sampled:K or difference.")
rayprobe_cli_test(run_rsa_settings_list EXIT 0 THREADS
  ARGS run --scenes tetra:1 --rsa grid:rule=regular,D=2,bvh:leaf=4 --repeats 1 --resolution 8
  STDOUT "Minimum test output: grid:rule=regular,D=2.*Minimum test output: bvh:.*leaf=4")
rayprobe_cli_test(run_recordings_on_disk EXIT 0
  ARGS run --scenes tetra:1 --rsa bvh --repeats 1 --resolution 16 --recordings ${cli_out}/recs
  STDERR "tetra:1 bvh.*recording 8\\.[0-9][0-9] bytes/query in .*recs/tetra_1_bvh\\.rprec"
  STDOUT "Minimum test output: bvh"
  REMOVE ${cli_out}/recs/tetra_1_bvh.rprec FILE_EXISTS ${cli_out}/recs/tetra_1_bvh.rprec)
rayprobe_cli_test(run_compare_pair EXIT 0 THREADS
  ARGS run --scenes tetra:1 --rsa bvh,naive --repeats 1 --resolution 16 --compare bvh/naive
  STDOUT "Comparison \\(docs/method.md §7\\): bvh.* / naive.*speed: TR - TAPP.*tetra:1: A = bvh")
rayprobe_cli_test(run_compare_unknown EXIT 2
  ARGS run --scenes tetra:1 --rsa bvh --compare bvh/kdtree STDERR "'kdtree' is not one of the RSAs of --rsa")
if(TARGET rayprobe_embree)
  rayprobe_cli_test(run_embree_modes EXIT 0 THREADS
    ARGS run --scenes tetra:1 --rsa embree,embree-user,embree-bvh,bvh --repeats 1 --resolution 16 --compare bvh/embree
    STDOUT "Minimum test output: embree:.*tetra:1 +4 +n/o +n/o .*Minimum test output: embree-user.*Minimum test output: embree-bvh.*Comparison .*bvh.* / embree")
endif()
rayprobe_cli_test(run_thread_cpu_clock EXIT 0 THREADS
  ARGS run --scenes tetra:1 --rsa bvh --repeats 1 --resolution 16 --threads 2 --json ${cli_out}/run_cpu.json
  STDOUT "time base: work: CPU time summed over the threads of each run"
  REMOVE ${cli_out}/run_cpu.json FILE_EXISTS ${cli_out}/run_cpu.json
  FILE_REGEX "\"TR_estimator\": \"thread-cpu\".*\"TR_wall\": [0-9]")
rayprobe_cli_test(run_wall_clock_needs_one_thread EXIT 2
  ARGS run --scenes tetra:1 --rsa bvh --clock wall --threads 2 STDERR "--clock wall times runs of one thread only")
rayprobe_cli_test(run_cpu_pinned EXIT 0
  ARGS run --scenes tetra:1 --rsa bvh --repeats 1 --resolution 16 --cpu 0 STDOUT "CPU: every run on CPU 0")
rayprobe_cli_test(run_cpu_bad EXIT 2
  ARGS run --scenes tetra:1 --rsa bvh --cpu fast STDERR "--cpu: must be start, none or a CPU number")
rayprobe_cli_test(run_cpu_needs_one_thread EXIT 2
  ARGS run --scenes tetra:1 --rsa bvh --cpu 0 --threads 2 STDERR "--cpu N pins runs of one thread only")
rayprobe_cli_test(run_ideal_bad EXIT 2
  ARGS run --scenes tetra:1 --rsa bvh --ideal shared STDERR "--ideal: shared not in .pooled,own.")
# The Y figures do not depend on the thread count (one time base: CPU time summed over the
# threads), and with identical recordings two RSAs' own replays give one TMIN_RSA, whichever way
# their experiments are scheduled. Generous bands (the machine is shared); a factor of 2 fails.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(compare_runs ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/compare_runs.py $<TARGET_FILE:rayprobe_cli>)
  set(small_run --scenes balls:2,mount:3 --rsa kdtree,bvh --resolution 160 --repeats 5)
  set(timing_env)
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")  # runs checked for errors and races, not timed
    set(small_run --scenes balls:1,mount:2 --rsa kdtree,bvh --resolution 32 --repeats 1)
    set(timing_env RAYPROBE_UNTIMED=1)
  endif()
  add_test(NAME cli/run_y_figures_same_on_1_and_2_threads
    COMMAND ${compare_runs} ${cli_out}/threads YRUN,YAPP 1.5 --common ${small_run} --a --threads 1 --b --threads 2)
  foreach(order turns sequence)
    add_test(NAME cli/run_own_replays_agree_in_${order}
      COMMAND ${compare_runs} ${cli_out}/own_${order} TMIN_RSA 1.25 --rows --common ${small_run} --ideal own --a --order ${order})
  endforeach()
  set_tests_properties(cli/run_y_figures_same_on_1_and_2_threads cli/run_own_replays_agree_in_turns
    cli/run_own_replays_agree_in_sequence PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE  # timed: alone
    ENVIRONMENT "${timing_env}")
  set_tests_properties(cli/run_y_figures_same_on_1_and_2_threads cli/run_own_replays_agree_in_turns
    PROPERTIES LABELS threads)  # two threads, and two RSAs taking turns
elseif(RAYPROBE_REQUIRE_ALL)
  message(FATAL_ERROR "the thread-count and ideal-RSA CLI tests need python3 (Debian: python3)")
endif()
rayprobe_cli_test(compare_two_rsas EXIT 0 ARGS compare ${cli_out}/run.json ${cli_out}/run.json --a bvh --b naive
  STDOUT "memory: NG \\+ NE.*intersection tests per hit: rITM.*tetra:1: A = bvh.*B = naive"
  REQUIRES cli_run_json)
rayprobe_cli_test(compare_needs_choice EXIT 2 ARGS compare ${cli_out}/run.json ${cli_out}/run.json
  STDERR "holds 2 RSAs.*choose one with --a" REQUIRES cli_run_json)
rayprobe_cli_test(compare_not_json EXIT 1 ARGS compare ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt ${cli_out}/run.json
  STDERR "\\[rayprobe.cli\\].*not valid JSON" REQUIRES cli_run_json)
rayprobe_cli_test(run_occluder_found EXIT 0 THREADS
  ARGS run --scenes tetra:1 --rsa bvh,kdtree --repeats 1 --resolution 16 --occluder found
  STDOUT "shadow replays: the occluder the RSA met first")
rayprobe_cli_test(run_occluder_bad EXIT 2 ARGS run --scenes tetra:1 --occluder any STDERR "--occluder: any not in .nearest,found.")
rayprobe_cli_test(run_summary_fastest EXIT 0
  ARGS run --scenes tetra:1 --rsa bvh --repeats 3 --resolution 16 --summary fastest --json ${cli_out}/fastest.json
  STDOUT "repeats: 3 timed runs and 3 replays after 1 of each discarded .warm-up., TB the second of two builds. each time its fastest repeat"
  REMOVE ${cli_out}/fastest.json FILE_EXISTS ${cli_out}/fastest.json
  FILE_REGEX "\"TR_spread\": {[^}]*\"repeats\": 3,[^}]*\"samples\"" SETUP cli_fastest_json)
# A file with samples reads back.
rayprobe_cli_test(compare_fastest EXIT 0 ARGS compare ${cli_out}/fastest.json ${cli_out}/fastest.json
  STDOUT "tetra:1: A = bvh.*B = bvh" REQUIRES cli_fastest_json)
rayprobe_cli_test(run_identical_recordings EXIT 0 THREADS
  ARGS run --scenes tetra:1,balls:1 --rsa bvh,kdtree --repeats 1 --resolution 16
  STDOUT "order: on each scene the RSAs take turns.*Ideal RSA: the RSAs' recordings are identical on 2 of 2 scenes")
rayprobe_cli_test(run_order_sequence EXIT 0
  ARGS run --scenes tetra:1 --rsa bvh,kdtree --repeats 2 --resolution 16 --order sequence
  STDOUT "order: each RSA's experiment whole, one after another")
rayprobe_cli_test(run_order_bad EXIT 2 ARGS run --scenes tetra:1 --order random STDERR "--order: random not in .turns,sequence.")
rayprobe_cli_test(run_summary_bad EXIT 2 ARGS run --scenes tetra:1 --summary mean STDERR "--summary: mean not in .median,fastest.")
# Typed options with ranges, and the help of each command (CLI11).
rayprobe_cli_test(run_help EXIT 0 ARGS run --help
  STDOUT "usage: rayprobe run .*Measures RSAs on scenes.*options:.*--scenes LIST +comma-separated scenes.*-k, --repeats K +timed runs.*--clock C +the time base.*--compare A/B +print the")
rayprobe_cli_test(run_repeats_out_of_range EXIT 2 ARGS run --scenes tetra:1 --repeats 0
  STDERR "--repeats: Value 0 not in range 1 to 1000.*usage: rayprobe run")
rayprobe_cli_test(run_threads_not_a_number EXIT 2 ARGS run --scenes tetra:1 -j two STDERR "--threads: Value two not in range 0 to 256")
rayprobe_cli_test(run_max_cv_not_positive EXIT 2 ARGS run --scenes tetra:1 --max-cv 0 STDERR "--max-cv: must be positive, not 0")
rayprobe_cli_test(run_bad_format EXIT 2 ARGS run --scenes tetra:1 --format xml STDERR "--format: xml not in .text,")
rayprobe_cli_test(run_empty_rsa_item EXIT 2 ARGS run --scenes tetra:1 --rsa bvh,,grid STDERR "--rsa: empty item in the RSA list")
rayprobe_cli_test(measure_help EXIT 0 ARGS measure --help
  STDOUT "usage: rayprobe measure .*Measures a renderer whose render.*arguments:.*CMD +the renderer's command.*-e, --estimator E +TMIN_RSA estimator: batch.*--show-output +the renderer's")
rayprobe_cli_test(measure_no_command EXIT 2 ARGS measure --repeats 2 STDERR "no command to measure: give it after '--'.*usage: rayprobe measure")
rayprobe_cli_test(measure_bad_estimator EXIT 2 ARGS measure --estimator sampled:4 -- true
  STDERR "--estimator: sampled:4 not in .batch,per-call.")
rayprobe_cli_test(measure_bad_tit_estimator EXIT 2 ARGS measure --tit-estimator per-call -- true
  STDERR "--tit-estimator: per-call not in .cost-model,none.")

# The ideal RSA's cost programs run to the end (their figures are for a quiet machine; here only
# that they run, and that with the nearest occluder every RSA records the same answers).
if(TARGET bench_replay)
  rayprobe_program_test(cli/bench_replay_runs PROGRAM $<TARGET_FILE:bench_replay> EXIT 0
    ARGS --repeats 1 --passes 1 --res 16 tetra:1 balls:1
    STDOUT "balls:1 [^\\n]* 8\\.00 [^\\n]*\\nmedian over scenes: recording overhead")
endif()
if(TARGET replay_answers)
  rayprobe_program_test(cli/replay_answers_nearest PROGRAM $<TARGET_FILE:replay_answers> EXIT 0
    ARGS --occluder nearest --res 32 gears:1 rings:1
    STDOUT "occluder nearest.*rings:1 +bvh +closest: +[1-9][0-9]* hits, +0 differ. any-hit: +[1-9][0-9]* occluded, +0 differ")
  set_tests_properties(cli/replay_answers_nearest PROPERTIES FAIL_REGULAR_EXPRESSION " [1-9][0-9]* differ")
endif()
