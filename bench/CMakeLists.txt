# Benchmarks (Google Benchmark). Run them with bench/compare_with_scipy.py (see the README).
add_executable(analytic_signal_bench analytic_signal_bench.cpp)
target_link_libraries(analytic_signal_bench PRIVATE damprig::reduce benchmark::benchmark)
damprig_target_options(analytic_signal_bench)

add_executable(reduce_pipeline_bench reduce_pipeline_bench.cpp)
target_link_libraries(reduce_pipeline_bench PRIVATE damprig::reduce benchmark::benchmark)
damprig_target_options(reduce_pipeline_bench)

# Peak extra memory of one analytic-signal call, from the process's high-water mark.
add_executable(analytic_signal_memory analytic_signal_memory.cpp)
target_link_libraries(analytic_signal_memory PRIVATE damprig::reduce)
damprig_target_options(analytic_signal_memory)

add_executable(rig_reduce_bench rig_reduce_bench.cpp)
target_link_libraries(rig_reduce_bench PRIVATE damprig::rig benchmark::benchmark)
damprig_target_options(rig_reduce_bench)
