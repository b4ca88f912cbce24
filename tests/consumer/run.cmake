# Configures, builds and runs the consumer project twice: with add_subdirectory, and with
# find_package against a fresh install of rayprobe.
foreach(v SOURCE_DIR WORK_DIR CONSUMER_DIR CMAKE_GENERATOR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run.cmake needs -D${v}=...")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${name}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

# 1. add_subdirectory
step("configure (add_subdirectory)" ${CMAKE_COMMAND} -S ${CONSUMER_DIR}/project -B ${WORK_DIR}/sub
     -G ${CMAKE_GENERATOR} -DRAYPROBE_SOURCE_DIR=${SOURCE_DIR})
step("build (add_subdirectory)" ${CMAKE_COMMAND} --build ${WORK_DIR}/sub)
step("run (add_subdirectory)" ${WORK_DIR}/sub/consumer)
if(NOT step_output MATCHES "enabled=1 queries=9 hits=3\nprobe: NRAYS=12 rITM=12.00\n")
  message(FATAL_ERROR "unexpected output: ${step_output}")
endif()

# 2. install, then find_package
step("configure rayprobe" ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/rayprobe -G ${CMAKE_GENERATOR}
     -DRAYPROBE_BUILD_TESTS=OFF -DRAYPROBE_BUILD_EXAMPLES=OFF -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix)
step("install rayprobe" ${CMAKE_COMMAND} --install ${WORK_DIR}/rayprobe)
step("configure (find_package)" ${CMAKE_COMMAND} -S ${CONSUMER_DIR}/project -B ${WORK_DIR}/pkg
     -G ${CMAKE_GENERATOR} -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
step("build (find_package)" ${CMAKE_COMMAND} --build ${WORK_DIR}/pkg)
step("run (find_package)" ${WORK_DIR}/pkg/consumer)
if(NOT step_output MATCHES "enabled=1 queries=9 hits=3\nprobe: NRAYS=12 rITM=12.00\n")
  message(FATAL_ERROR "unexpected output: ${step_output}")
endif()
# Where rayprobe found Embree 3, its install exports rayprobe::embree and the consumer uses it.
if(EXISTS ${WORK_DIR}/rayprobe/CMakeCache.txt)
  file(STRINGS ${WORK_DIR}/rayprobe/CMakeCache.txt embree_dir REGEX "^embree_DIR:PATH=")
  if(embree_dir AND NOT embree_dir MATCHES "NOTFOUND")
    if(NOT EXISTS ${WORK_DIR}/pkg/consumer_embree)
      message(FATAL_ERROR "rayprobe was configured with Embree, but the installed package gave no rayprobe::embree")
    endif()
    step("run (find_package, Embree)" ${WORK_DIR}/pkg/consumer_embree)
    if(NOT step_output MATCHES "embree: 1 object, hit 0")
      message(FATAL_ERROR "unexpected output of consumer_embree: ${step_output}")
    endif()
  endif()
endif()

# 3. find_package of an install made with RAYPROBE_ENABLE=OFF: consumers get the hooks compiled out
step("configure rayprobe (off)" ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/rayprobe-off -G ${CMAKE_GENERATOR}
     -DRAYPROBE_ENABLE=OFF -DRAYPROBE_BUILD_TESTS=OFF -DRAYPROBE_BUILD_EXAMPLES=OFF
     -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix-off)
step("install rayprobe (off)" ${CMAKE_COMMAND} --install ${WORK_DIR}/rayprobe-off)
step("configure (find_package, off)" ${CMAKE_COMMAND} -S ${CONSUMER_DIR}/project -B ${WORK_DIR}/pkg-off
     -G ${CMAKE_GENERATOR} -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix-off)
step("build (find_package, off)" ${CMAKE_COMMAND} --build ${WORK_DIR}/pkg-off)
step("run (find_package, off)" ${WORK_DIR}/pkg-off/consumer)
if(NOT step_output MATCHES "enabled=0 queries=0 hits=0\nprobe refused: [^\n]*counted no traversal step and no intersection test")
  message(FATAL_ERROR "unexpected output with RAYPROBE_ENABLE=OFF: ${step_output}")
endif()
