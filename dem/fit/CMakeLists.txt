# damprig::dem_fit: calibration of the DEM's contact parameters against measured decays with Ceres
# (docs/dem-fit.md). It runs DEM cases and reduces them in-process with the rig's code, so it
# depends on dem_recording (dem and rig).
find_package(Boost 1.71 REQUIRED)  # header-only: Boost.Random's Sobol sequence
add_library(damprig_dem_fit
  src/calibration.cpp
  src/damping_curve.cpp
  src/emulator.cpp
  src/exploration.cpp
  src/fit_config.cpp
  src/fit_file.cpp
  src/fit_plot.cpp
  src/fit_report.cpp
  src/noise_model.cpp
  src/posterior.cpp
  src/prediction.cpp
  src/run_cache.cpp
  src/search.cpp
  src/targets.cpp
  src/trial_runs.cpp)
add_library(damprig::dem_fit ALIAS damprig_dem_fit)
set_target_properties(damprig_dem_fit PROPERTIES EXPORT_NAME dem_fit)
target_include_directories(damprig_dem_fit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(damprig_dem_fit PRIVATE ${DAMPRIG_CORE_PRIVATE_INCLUDE_DIR})
target_link_libraries(damprig_dem_fit
  PUBLIC damprig::dem_recording
  PRIVATE Ceres::ceres Boost::headers Eigen3::Eigen tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json HDF5::HDF5)
damprig_target_options(damprig_dem_fit)

install(TARGETS damprig_dem_fit EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
