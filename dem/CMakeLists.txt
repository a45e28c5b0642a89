add_library(damprig_dem
  src/bed_state.cpp
  src/contact_law.cpp
  src/neighbour_list.cpp
  src/dem_case.cpp
  src/diagnostics.cpp
  src/procedure.cpp
  src/simulation.cpp
  src/vtk_output.cpp)
add_library(damprig::dem ALIAS damprig_dem)
set_target_properties(damprig_dem PROPERTIES EXPORT_NAME dem)
target_include_directories(damprig_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(tomlplusplus REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
# Bed files are written with damprig::core's private HDF5 layer; hid_t stays behind src/.
target_include_directories(damprig_dem PRIVATE ${DAMPRIG_CORE_PRIVATE_INCLUDE_DIR})
target_link_libraries(damprig_dem PUBLIC damprig::core Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX HDF5::HDF5)
damprig_target_options(damprig_dem)
# sqrt without the errno branch (the DEM never takes the root of a negative number), and no
# floating-point traps (nothing enables them): GCC may then compute both sides of a select, which
# is what lets it vectorise the contact blocks (ContactLaw::update_block). Neither changes a value.
target_compile_options(damprig_dem PRIVATE -fno-math-errno -fno-trapping-math)
# The step's hot functions in an SSE2 and an AVX2 version, the loader picking (src/simd_clones.hpp);
# a native build is for this processor already.
if(DAMPRIG_SIMD_DISPATCH AND NOT DAMPRIG_NATIVE_ARCH)
  target_compile_definitions(damprig_dem PRIVATE DAMPRIG_SIMD_DISPATCH)
endif()

install(TARGETS damprig_dem EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Where the DEM meets the rig's formats (a target of its own: dem and rig stay independent).
add_subdirectory(recording)

# The calibration against measured decays (Ceres; depends on dem_recording).
add_subdirectory(fit)
