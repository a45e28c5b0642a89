add_library(damprig_dem
  src/contact_law.cpp
  src/dem_case.cpp
  src/simulation.cpp
  src/vtk_output.cpp)
add_library(damprig::dem ALIAS damprig_dem)
set_target_properties(damprig_dem PROPERTIES EXPORT_NAME dem)
target_include_directories(damprig_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(tomlplusplus REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(damprig_dem PUBLIC damprig::core Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX)
damprig_target_options(damprig_dem)
# sqrt without the errno branch (the DEM never takes the root of a negative number).
target_compile_options(damprig_dem PRIVATE -fno-math-errno)

install(TARGETS damprig_dem EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
