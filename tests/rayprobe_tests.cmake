# Helpers of rayprobe's test directories (included by tests/CMakeLists.txt).
#
# rayprobe_discover_tests(<target> <prefix>)
#   Registers every test case of the Catch2 program <target> as the ctest test <prefix><name>:
#   - a test whose name matches nothing fails (-w NoTests; Catch2 2.13 exits 0 otherwise);
#   - the build fails when a test name holds a character that discovery or Catch2's test specs
#     would change (check_test_names.cmake), before the tests are registered;
#   - the test cases tagged [serial] (they time work) run alone (RUN_SERIAL);
#   - the test cases tagged [threads], the ones that start threads, get the ctest label "threads"
#     (the ThreadSanitizer stage of scripts/test.sh runs that label). Each test is told through
#     RAYPROBE_THREADS_LABEL whether it has the label; catch_main.cpp fails an unlabelled test that
#     starts a thread, and a labelled one that starts none;
#   - <target> and <prefix> are listed in <build>/tests/catch_programs.txt, for the check of
#     scripts/check_test_count.py that ctest ran every test case each program lists.
#
# rayprobe_program_test(<name> PROGRAM <exe> EXIT <code> [ARGS <arg>...] [STDOUT <regex>]
#                       [STDERR <regex>] [REMOVE <file>] [FILE_EXISTS <file>] [FILE_REGEX <regex>]
#                       [NO_MATCH <glob>] [SETUP <fixture>] [REQUIRES <fixture>] [TIMEOUT <s>]
#                       [LABELS <label>])
#   Runs <exe> through tests/cli/run_cli.cmake, which checks the exit code, the output and the
#   files written. Regexes must not contain ";" (a CMake list separator): write "." instead; "\\n"
#   (the two characters) stands for a newline.

set(RAYPROBE_TESTS_DIR ${CMAKE_CURRENT_LIST_DIR})

# Test cases that start threads but carry no [threads] tag in their file, by full name (a name
# here must not contain "," or "["). Each gets the label all the same.
set(RAYPROBE_THREADS_UNTAGGED)

function(rayprobe_discover_tests target prefix)
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${target}>
      -P ${RAYPROBE_TESTS_DIR}/check_test_names.cmake
    VERBATIM)
  set(threads "[threads]~[serial]~[.]")
  set(others "~[threads]~[serial]~[.]")
  foreach(name IN LISTS RAYPROBE_THREADS_UNTAGGED)
    string(REPLACE "," "\\," name "${name}")
    string(APPEND threads ",${name}")
    string(APPEND others "~${name}")
  endforeach()
  catch_discover_tests(${target} TEST_PREFIX "${prefix}" TEST_SPEC "${others}"
    EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 600 ENVIRONMENT RAYPROBE_THREADS_LABEL=0)
  catch_discover_tests(${target} TEST_PREFIX "${prefix}" TEST_SPEC "${threads}"
    EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 600 LABELS threads ENVIRONMENT RAYPROBE_THREADS_LABEL=1)
  # [serial]: a test that times work, run alone (no other test on the machine's cores).
  catch_discover_tests(${target} TEST_PREFIX "${prefix}" TEST_SPEC "[serial]~[threads]~[.]"
    EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE ENVIRONMENT RAYPROBE_THREADS_LABEL=0)
  catch_discover_tests(${target} TEST_PREFIX "${prefix}" TEST_SPEC "[serial][threads]~[.]"
    EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS threads ENVIRONMENT RAYPROBE_THREADS_LABEL=1)
  set_property(GLOBAL APPEND PROPERTY RAYPROBE_CATCH_PROGRAMS "${prefix}\t$<TARGET_FILE:${target}>")
endfunction()

# Writes <build>/tests/catch_programs.txt: "<prefix>\t<program>" per line (after every
# rayprobe_discover_tests call).
function(rayprobe_write_catch_programs)
  get_property(programs GLOBAL PROPERTY RAYPROBE_CATCH_PROGRAMS)
  list(JOIN programs "\n" content)
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/tests/catch_programs.txt CONTENT "${content}\n")
endfunction()

function(rayprobe_program_test name)
  cmake_parse_arguments(T ""
    "PROGRAM;EXIT;STDOUT;STDERR;REMOVE;FILE_EXISTS;FILE_REGEX;NO_MATCH;SETUP;REQUIRES;TIMEOUT;LABELS"
    "ARGS" ${ARGN})
  if(T_UNPARSED_ARGUMENTS)  # a regex with ";" falls apart into a list: its tail lands here
    message(FATAL_ERROR "test ${name}: '${T_UNPARSED_ARGUMENTS}' belongs to no keyword "
      "(a regex with \";\"? write \".\")")
  endif()
  string(REPLACE ";" "|" args "${T_ARGS}")
  set(defs -DPROGRAM=${T_PROGRAM} "-DARGS=${args}" -DEXIT=${T_EXIT})
  foreach(key STDOUT STDERR REMOVE FILE_EXISTS FILE_REGEX NO_MATCH)
    if(DEFINED T_${key})
      list(APPEND defs "-D${key}=${T_${key}}")
    endif()
  endforeach()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${RAYPROBE_TESTS_DIR}/cli/run_cli.cmake)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  foreach(key SETUP REQUIRES LABELS)
    set(property_SETUP FIXTURES_SETUP)
    set(property_REQUIRES FIXTURES_REQUIRED)
    set(property_LABELS LABELS)
    if(T_${key})
      set_tests_properties(${name} PROPERTIES ${property_${key}} ${T_${key}})
    endif()
  endforeach()
endfunction()
