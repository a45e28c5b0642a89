# The shared core (errors, version, atomic outputs) is a target of its own.
add_subdirectory(core)

add_library(damprig_reduce
  src/analytic_signal.cpp
  src/decay_cycles.cpp
  src/dimensionless_groups.cpp
  src/fftw_plan_cache.cpp
  src/free_decay.cpp
  src/freevib.cpp
  src/hvd.cpp
  src/log_decrement.cpp
  src/rotation_lines.cpp
  src/signal_table.cpp
  src/spectrum.cpp
  src/unit_scale.cpp
  src/viscous_decay_fit.cpp
  src/zero_phase_filter.cpp)
add_library(damprig::reduce ALIAS damprig_reduce)
set_target_properties(damprig_reduce PROPERTIES OUTPUT_NAME damprig_reduce EXPORT_NAME reduce)
target_include_directories(damprig_reduce PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(damprig_reduce PUBLIC cxx_std_20)
# FFTW and Ceres stay behind src/: nothing of them is in a public header.
target_link_libraries(damprig_reduce
  PUBLIC damprig::core Eigen3::Eigen
  PRIVATE PkgConfig::FFTW3 Ceres::ceres Threads::Threads)
damprig_target_options(damprig_reduce)

install(TARGETS damprig_reduce EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
