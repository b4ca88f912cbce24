# The rayprobe command-line program (target rayprobe_cli, installed name `rayprobe`).
add_executable(rayprobe_cli
  main.cpp
  options.cpp
  atomic_output.cpp
  scene_files.cpp
  cmd_scene.cpp
  run_specs.cpp
  result_json.cpp
  rsa_build.cpp
  cmd_run.cpp
  cmd_measure.cpp
  cmd_compare.cpp)
set_target_properties(rayprobe_cli PROPERTIES OUTPUT_NAME rayprobe)
target_link_libraries(rayprobe_cli PRIVATE rayprobe::testbed CLI11::CLI11)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(rayprobe_cli PRIVATE nlohmann_json::nlohmann_json)
if(TARGET rayprobe_gltf)
  target_link_libraries(rayprobe_cli PRIVATE rayprobe::gltf)
  target_compile_definitions(rayprobe_cli PRIVATE RAYPROBE_HAVE_GLTF=1)
endif()
if(TARGET rayprobe_embree)
  target_link_libraries(rayprobe_cli PRIVATE rayprobe::embree)
  target_compile_definitions(rayprobe_cli PRIVATE RAYPROBE_HAVE_EMBREE=1)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(rayprobe_cli PRIVATE -Wall -Wextra)
endif()
