# The estimator study: every estimator of TMIN_RSA and T_IT on a workload of known cost.
if(TARGET rayprobe_testbed)
  add_executable(estimator_study estimator_study.cpp)
  target_link_libraries(estimator_study PRIVATE rayprobe::testbed rayprobe_example_options)
endif()
