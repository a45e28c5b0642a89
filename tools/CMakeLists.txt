find_package(tomlplusplus REQUIRED)
add_executable(damprig
  main.cpp
  cli_support.cpp
  decay_command.cpp
  dem_command.cpp
  dem_fit_command.cpp
  mpi_runs.cpp
  hilbert_command.cpp
  hvd_command.cpp
  import_command.cpp
  beam_command.cpp
  calibrate_command.cpp
  characterize_command.cpp
  plot_command.cpp
  reduce_command.cpp
  report_command.cpp
  synth_command.cpp)
target_link_libraries(damprig PRIVATE damprig::reduce damprig::rig damprig::dem damprig::dem_recording damprig::dem_fit CLI11::CLI11 nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus)
damprig_target_options(damprig)
# Every command includes CLI11 and nlohmann/json, header-only: compiled one by one, each file paid
# for them again (about a minute per file in the sanitizer build). Two batches keep both cores busy.
set_target_properties(damprig PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
install(TARGETS damprig EXPORT damprigTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# MPI (Open MPI, libopenmpi-dev) spreads the DEM runs of `damprig dem fit` over ranks; without it the
# fit runs on threads.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(damprig PRIVATE MPI::MPI_CXX)
  target_compile_definitions(damprig PRIVATE DAMPRIG_HAVE_MPI=1)
endif()
