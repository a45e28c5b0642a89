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

# The DEM on the 1000-ball bed, side by side with LIGGGHTS in bench/compare_with_liggghts.py.
add_executable(dem_bench dem_bench.cpp)
target_link_libraries(dem_bench PRIVATE damprig::dem benchmark::benchmark)
target_compile_definitions(dem_bench PRIVATE DAMPRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
damprig_target_options(dem_bench)

# Our side of the LIGGGHTS validation cases (docs/dem-validation.md).
add_executable(dem_peer_cases dem_peer_cases.cpp)
target_link_libraries(dem_peer_cases PRIVATE damprig::dem)
damprig_target_options(dem_peer_cases)

# Accuracy of the per-cycle estimators at a decay's edges, on the test suite's known decays
# (docs/algorithms.md); needs the test support library.
if(TARGET damprig_test_support)
  add_executable(decay_edge_accuracy decay_edge_accuracy.cpp)
  target_link_libraries(decay_edge_accuracy PRIVATE damprig::reduce damprig_test_support)
  damprig_target_options(decay_edge_accuracy)
  # Coverage of the per-cycle standard errors on decays of known zeta and f_n (docs/performance.md).
  add_executable(cycle_error_coverage cycle_error_coverage.cpp)
  target_link_libraries(cycle_error_coverage PRIVATE damprig::reduce damprig_test_support)
  damprig_target_options(cycle_error_coverage)
endif()

# A short DEM run's numbers as one hash: CI compares the default build's with a
# DAMPRIG_NATIVE_ARCH build's (.ci/run).
add_executable(dem_fingerprint dem_fingerprint.cpp)
target_link_libraries(dem_fingerprint PRIVATE damprig::dem)
damprig_target_options(dem_fingerprint)

# The machine's clock and the cache-line round trip between two threads (README, DEM speed).
add_executable(machine_probe machine_probe.cpp)
target_link_libraries(machine_probe PRIVATE Threads::Threads)
damprig_target_options(machine_probe)
