find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
# MATLAB v5 and v7.3 recordings (damprig import): Debian's libmatio-dev.
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)

add_library(damprig_rig
  src/beam_model.cpp
  src/campaign.cpp
  src/campaign_report.cpp
  src/damping_zones.cpp
  src/gnuplot_plots.cpp
  src/reduction.cpp
  src/results.cpp
  src/daq_import.cpp
  src/segmentation.cpp
  src/strain_calibration.cpp
  src/system_characterization.cpp
  src/tacho.cpp
  src/virtual_rig.cpp
  src/recording.cpp)
add_library(damprig::rig ALIAS damprig_rig)
set_target_properties(damprig_rig PROPERTIES EXPORT_NAME rig)
target_include_directories(damprig_rig PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# HDF5 and toml++ stay behind src/.
target_include_directories(damprig_rig PRIVATE ${DAMPRIG_CORE_PRIVATE_INCLUDE_DIR})
target_link_libraries(damprig_rig PUBLIC damprig::reduce Threads::Threads PRIVATE HDF5::HDF5 PkgConfig::MATIO tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
damprig_target_options(damprig_rig)

install(TARGETS damprig_rig EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
