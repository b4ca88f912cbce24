# The instrumentation of the hobby path tracer as a unified diff (the plain tracer against the
# instrumented one with its markers taken out), and a check that docs/probe.md shows exactly it.
#   cmake -DPLAIN=<plain tracer.hpp> -DINSTRUMENTED=<tracer.hpp> -DDOC=<probe.md> -DOUT=<dir> -P instrumentation_diff.cmake
file(READ ${INSTRUMENTED} text)
string(REGEX REPLACE "\n[ ]*//-rayprobe [^\n]*" "" text "${text}")
string(REPLACE "  // +rayprobe\n" "\n" text "${text}")
file(WRITE ${OUT}/tracer.hpp "${text}")
file(COPY_FILE ${PLAIN} ${OUT}/tracer.hpp.orig)
execute_process(COMMAND diff -U1 tracer.hpp.orig tracer.hpp WORKING_DIRECTORY ${OUT}
  RESULT_VARIABLE rc OUTPUT_VARIABLE d)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "diff found no difference or failed (exit ${rc})")
endif()
string(REGEX REPLACE "^--- [^\n]*\n\\+\\+\\+ [^\n]*\n" "--- tracer.hpp (as it was)\n+++ tracer.hpp (instrumented)\n" d "${d}")
file(WRITE ${OUT}/instrumentation.diff "${d}")
string(REGEX MATCHALL "\n\\+" added "\n${d}")
list(LENGTH added n)
math(EXPR n "${n} - 1")  # the +++ line
file(READ ${DOC} doc)
string(FIND "${doc}" "${d}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "docs/probe.md does not show the current instrumentation; the diff is in ${OUT}/instrumentation.diff:\n${d}")
endif()
message(STATUS "docs/probe.md shows the instrumentation: ${n} lines added or changed")
