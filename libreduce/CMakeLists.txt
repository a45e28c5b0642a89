configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_library(damprig_reduce
  src/analytic_signal.cpp
  src/decay_cycles.cpp
  src/dimensionless_groups.cpp
  src/error.cpp
  src/fftw_plan_cache.cpp
  src/free_decay.cpp
  src/freevib.cpp
  src/hvd.cpp
  src/log_decrement.cpp
  src/output_file.cpp
  src/rotation_lines.cpp
  src/signal_table.cpp
  src/spectrum.cpp
  src/viscous_decay_fit.cpp
  src/zero_phase_filter.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_library(damprig::reduce ALIAS damprig_reduce)
set_target_properties(damprig_reduce PROPERTIES OUTPUT_NAME damprig_reduce EXPORT_NAME reduce)
target_include_directories(damprig_reduce PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(damprig_reduce PUBLIC cxx_std_20)
# FFTW, Ceres and OpenSSL stay behind src/: nothing of them is in a public header.
target_link_libraries(damprig_reduce
  PUBLIC Eigen3::Eigen
  PRIVATE PkgConfig::FFTW3 Ceres::ceres OpenSSL::Crypto Threads::Threads)
damprig_target_options(damprig_reduce)

install(TARGETS damprig_reduce EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
