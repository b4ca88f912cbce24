# adversarial: hard queries per scene against every RSA, compared with naive (tp/adversarial.hpp).
add_executable(adversarial adversarial.cpp)
target_link_libraries(adversarial PRIVATE rayprobe::testbed rayprobe_example_options)
# The Embree modes join the RSAs when the adapter is built.
if(TARGET rayprobe_embree)
  target_link_libraries(adversarial PRIVATE rayprobe::embree)
  target_compile_definitions(adversarial PRIVATE RAYPROBE_ADVERSARIAL_EMBREE=1)
endif()
