# Google Benchmark programs: the SPD matrix as benchmarks, the converter of their JSON back to the
# paper table, micro-benchmarks of the performance model's costs (C_succ, C_fail, C_TS), and the
# reference RSAs' build and trace throughput.

if(TARGET rayprobe_benchmark)
  # rayprobe_gbench_table x.json [--markdown]: a --benchmark_out file as the paper-style table.
  add_executable(rayprobe_gbench_table gbench_table.cpp)
  target_link_libraries(rayprobe_gbench_table PRIVATE rayprobe::benchmark rayprobe_example_options)

  if(TARGET rayprobe_testbed)
    # The SPD scenes × reference RSAs, one benchmark per cell carrying the minimum test output.
    add_executable(rayprobe_gbench gbench_spd.cpp)
    target_link_libraries(rayprobe_gbench PRIVATE rayprobe::benchmark rayprobe::testbed rayprobe_example_options)

    # Cost per intersection test of each primitive kind and per traversal step of each RSA.
    add_executable(rayprobe_gbench_costs gbench_costs.cpp)
    target_link_libraries(rayprobe_gbench_costs PRIVATE rayprobe::benchmark rayprobe::testbed rayprobe_example_options)

    # Build and trace throughput (objects/s, queries/s on 1 and 2 threads) of the reference RSAs.
    add_executable(rayprobe_gbench_throughput gbench_throughput.cpp)
    target_link_libraries(rayprobe_gbench_throughput PRIVATE rayprobe::benchmark rayprobe::testbed rayprobe_example_options)

    # The probe's run-time switch against hooks compiled out, on the kd-tree's and BVH's traversals.
    add_executable(bench_probe_cost bench_probe_cost.cpp)
    target_link_libraries(bench_probe_cost PRIVATE rayprobe::benchmark rayprobe::testbed rayprobe_example_options)

    # Where the recordings of several RSAs differ (any-hit occluders) and what their replays test.
    add_executable(replay_answers replay_answers.cpp)
    target_link_libraries(replay_answers PRIVATE rayprobe::benchmark rayprobe::testbed rayprobe_example_options)
  endif()
endif()
