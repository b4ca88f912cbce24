cmake_minimum_required(VERSION 3.16)
project(rayprobe VERSION 0.1.0 LANGUAGES CXX)

# rayprobe: header-only toolkit for comparing ray shooting algorithms (Havran & Purgathofer 2003).
# Layers are INTERFACE targets; each may use only the layers above it (see DESIGN.md).

option(RAYPROBE_ENABLE "Compile rayprobe's hooks and decorators in (0 turns them into nothing)" ON)
set(RAYPROBE_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(RAYPROBE_TOP_LEVEL ON)
endif()
option(RAYPROBE_BUILD_TESTS "Build rayprobe's tests" ${RAYPROBE_TOP_LEVEL})
option(RAYPROBE_BUILD_EXAMPLES "Build rayprobe's examples and command-line driver" ${RAYPROBE_TOP_LEVEL})
option(RAYPROBE_BUILD_BENCHMARKS
  "Build rayprobe's benchmark and study programs too (with the examples; off in the sanitizer builds)"
  ${RAYPROBE_BUILD_EXAMPLES})

option(RAYPROBE_REQUIRE_ALL
  "Stop the configuration when an optional dependency is missing (scripts/test.sh: ON)"
  OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# rayprobe_require(<found> <package> <debian package> <what it brings>): with RAYPROBE_REQUIRE_ALL,
# a missing optional dependency stops the configuration, naming what to install.
function(rayprobe_require found package debian what)
  if(RAYPROBE_REQUIRE_ALL AND NOT ${found})
    message(FATAL_ERROR "RAYPROBE_REQUIRE_ALL: ${package} not found (install the Debian package "
      "${debian}, e.g. with scripts/install-deps.sh); without it ${what} are left out")
  endif()
endfunction()

if(RAYPROBE_ENABLE)
  set(RAYPROBE_ENABLE_VALUE 1)
else()
  set(RAYPROBE_ENABLE_VALUE 0)
endif()

# ---- core: the standard library only ---------------------------------------------------------
add_library(rayprobe_core INTERFACE)
add_library(rayprobe::core ALIAS rayprobe_core)
set_target_properties(rayprobe_core PROPERTIES EXPORT_NAME core)
target_include_directories(rayprobe_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rayprobe_core INTERFACE cxx_std_17)
target_compile_definitions(rayprobe_core INTERFACE RAYPROBE_ENABLE_DEFAULT=${RAYPROBE_ENABLE_VALUE})
find_package(Threads REQUIRED)
target_link_libraries(rayprobe_core INTERFACE Threads::Threads)
set(RAYPROBE_EXPORTED rayprobe_core)

# ---- scene: core + GLM -----------------------------------------------------------------------
find_package(glm QUIET)
rayprobe_require(glm_FOUND GLM libglm-dev "the scene, testbed and glTF layers and their tests")
if(glm_FOUND)
  add_library(rayprobe_scene INTERFACE)
  add_library(rayprobe::scene ALIAS rayprobe_scene)
  set_target_properties(rayprobe_scene PROPERTIES EXPORT_NAME scene)
  target_link_libraries(rayprobe_scene INTERFACE rayprobe_core glm::glm)
  list(APPEND RAYPROBE_EXPORTED rayprobe_scene)

  # ---- gltf: scene + tinygltf (its own target) -------------------------------------------------
  find_package(TinyGLTF QUIET)
  rayprobe_require(TinyGLTF_FOUND TinyGLTF libtinygltf-dev "the glTF layer and its tests")
  if(TinyGLTF_FOUND)
    add_library(rayprobe_gltf INTERFACE)
    add_library(rayprobe::gltf ALIAS rayprobe_gltf)
    set_target_properties(rayprobe_gltf PROPERTIES EXPORT_NAME gltf)
    target_link_libraries(rayprobe_gltf INTERFACE rayprobe_scene TinyGLTF::TinyGLTF)
    list(APPEND RAYPROBE_EXPORTED rayprobe_gltf)
  endif()

  # ---- testbed: reference RSAs and testing procedures ------------------------------------------
  add_library(rayprobe_testbed INTERFACE)
  add_library(rayprobe::testbed ALIAS rayprobe_testbed)
  set_target_properties(rayprobe_testbed PROPERTIES EXPORT_NAME testbed)
  target_link_libraries(rayprobe_testbed INTERFACE rayprobe_scene)
  # PNG images through Debian's libstb (a compiled library with the implementations); PPM without.
  find_path(RAYPROBE_STB_INCLUDE stb_image_write.h PATH_SUFFIXES stb)
  find_library(RAYPROBE_STB_LIBRARY stb)
  set(stb_found FALSE)
  if(RAYPROBE_STB_INCLUDE AND RAYPROBE_STB_LIBRARY)
    set(stb_found TRUE)
  endif()
  rayprobe_require(stb_found stb libstb-dev "PNG images (and their tests)")
  if(RAYPROBE_STB_INCLUDE AND RAYPROBE_STB_LIBRARY)
    target_include_directories(rayprobe_testbed INTERFACE $<BUILD_INTERFACE:${RAYPROBE_STB_INCLUDE}>)
    target_link_libraries(rayprobe_testbed INTERFACE $<BUILD_INTERFACE:${RAYPROBE_STB_LIBRARY}>)
    target_compile_definitions(rayprobe_testbed INTERFACE $<BUILD_INTERFACE:RAYPROBE_HAVE_STB=1>)
  endif()
  list(APPEND RAYPROBE_EXPORTED rayprobe_testbed)
endif()

# ---- embree: Embree 3 adapter (adapters/embree; defines rayprobe::embree when Embree is found) ----
if(TARGET rayprobe_testbed AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/adapters/embree/CMakeLists.txt)
  add_subdirectory(adapters/embree)
endif()

# ---- povray: hooks for POV-Ray-style tracers (adapters/povray; core only) --------------------------
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/adapters/povray/CMakeLists.txt)
  add_subdirectory(adapters/povray)
endif()

# ---- benchmark: core + Google Benchmark + nlohmann_json (reads --benchmark_out files) ----------
find_package(benchmark QUIET)
rayprobe_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev
  "the benchmark layer, its programs and tests")
find_package(nlohmann_json 3 QUIET)
rayprobe_require(nlohmann_json_FOUND nlohmann_json nlohmann-json3-dev
  "the benchmark layer, its programs and tests")
if(benchmark_FOUND AND nlohmann_json_FOUND)
  add_library(rayprobe_benchmark INTERFACE)
  add_library(rayprobe::benchmark ALIAS rayprobe_benchmark)
  set_target_properties(rayprobe_benchmark PROPERTIES EXPORT_NAME benchmark)
  target_link_libraries(rayprobe_benchmark INTERFACE rayprobe_core benchmark::benchmark
    nlohmann_json::nlohmann_json)
  list(APPEND RAYPROBE_EXPORTED rayprobe_benchmark)
endif()

# ---- umbrella -----------------------------------------------------------------------------------
add_library(rayprobe INTERFACE)
add_library(rayprobe::rayprobe ALIAS rayprobe)
set_target_properties(rayprobe PROPERTIES EXPORT_NAME rayprobe)
target_link_libraries(rayprobe INTERFACE rayprobe_core)
list(APPEND RAYPROBE_EXPORTED rayprobe)

# ---- install / export ---------------------------------------------------------------------------
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${RAYPROBE_EXPORTED} EXPORT rayprobeTargets)
install(EXPORT rayprobeTargets NAMESPACE rayprobe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rayprobe)
configure_package_config_file(cmake/rayprobeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/rayprobeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rayprobe)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rayprobeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rayprobeConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/rayprobeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rayprobe)

# ---- tests and programs, only when top level ----------------------------------------------------
if(RAYPROBE_BUILD_TESTS)
  enable_testing()
endif()
if(RAYPROBE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(RAYPROBE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
