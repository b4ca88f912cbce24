# rayprobe::embree — the Embree 3 adapter (adapters/embree/include/rayprobe/embree/*.hpp).
# An adapter may use the core and the foreign library; this one also uses our scene layer
# (rayprobe_scene): its modes "embree-user" and "embree-bvh" call prepared_scene's exact tests,
# and all modes read the SPD primitives. It also reads two helpers of the testbed's BVH
# (rsa/detail/bvh_node.hpp), which are header-only in the same include tree.
find_package(embree 3 QUIET)
rayprobe_require(embree_FOUND "Embree 3" libembree-dev
  "the Embree adapter, its modes of rayprobe run and its tests")
if(embree_FOUND AND TARGET rayprobe_scene)
  add_library(rayprobe_embree INTERFACE)
  add_library(rayprobe::embree ALIAS rayprobe_embree)
  set_target_properties(rayprobe_embree PROPERTIES EXPORT_NAME embree)
  target_include_directories(rayprobe_embree INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(rayprobe_embree INTERFACE rayprobe_scene embree)
  # Installed beside the other layers and exported as rayprobe::embree (the package config then
  # looks for Embree 3).
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(RAYPROBE_EXPORTED ${RAYPROBE_EXPORTED} rayprobe_embree PARENT_SCOPE)
  # The side-by-side throughput of the three modes and the reference BVH (bench.cpp).
  option(RAYPROBE_EMBREE_BENCH "Build the Embree adapter's benchmark" ${RAYPROBE_BUILD_BENCHMARKS})
  if(RAYPROBE_EMBREE_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench.cpp)
    # Its command line through CLI11 and the examples' shared options (examples/common).
    find_package(CLI11 2 REQUIRED)
    add_executable(rayprobe_embree_bench bench.cpp)
    target_link_libraries(rayprobe_embree_bench PRIVATE rayprobe_embree rayprobe_testbed CLI11::CLI11)
    target_include_directories(rayprobe_embree_bench PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  endif()
endif()
