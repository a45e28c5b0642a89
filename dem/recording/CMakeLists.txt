# damprig::dem_recording: where the DEM meets the rig's file formats. A DEM run as a recording that
# `damprig reduce` reads, DEM sweeps over rotation speeds with their campaign manifest, campaigns
# recorded through the virtual rig (synth dem-campaign), so that a calibration can run simulations
# and reduce them in-process. dem and rig stay independent of each
# other; this target depends on both.
add_library(damprig_dem_recording
  src/dem_campaign.cpp
  src/run_recording.cpp
  src/sweep.cpp)
add_library(damprig::dem_recording ALIAS damprig_dem_recording)
set_target_properties(damprig_dem_recording PROPERTIES EXPORT_NAME dem_recording)
target_include_directories(damprig_dem_recording PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(damprig_dem_recording PUBLIC damprig::dem damprig::rig PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
damprig_target_options(damprig_dem_recording)

install(TARGETS damprig_dem_recording EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
