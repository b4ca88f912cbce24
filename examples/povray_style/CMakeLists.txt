# The POV-Ray-style tracer instrumented with the POV-Ray adapter (tests in tests/povray).
if(TARGET rayprobe_povray AND TARGET rayprobe_testbed)
  add_executable(rayprobe_povray_style main.cpp)
  target_link_libraries(rayprobe_povray_style PRIVATE rayprobe::povray rayprobe_testbed rayprobe_example_options)
  target_include_directories(rayprobe_povray_style PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(rayprobe_povray_style PRIVATE -Wall -Wextra)
endif()
