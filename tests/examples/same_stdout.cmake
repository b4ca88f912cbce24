# Runs programs A and B with the same ARGS (a ;-list) and fails unless both exit 0 with the same,
# non-empty standard output.
#   cmake -DA=<exe> -DB=<exe> "-DARGS=a;b" -P same_stdout.cmake
foreach(p A B)
  execute_process(COMMAND ${${p}} ${ARGS} RESULT_VARIABLE rc_${p} OUTPUT_VARIABLE out_${p} ERROR_VARIABLE err_${p})
  if(NOT rc_${p} EQUAL 0)
    message(FATAL_ERROR "${${p}} exited with ${rc_${p}}: ${err_${p}}")
  endif()
endforeach()
if(out_A STREQUAL "")
  message(FATAL_ERROR "${A} printed nothing")
endif()
if(NOT out_A STREQUAL out_B)
  message(FATAL_ERROR "the outputs differ:\n${A}: ${out_A}\n${B}: ${out_B}")
endif()
message(STATUS "both printed ${out_A}")
