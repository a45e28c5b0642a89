# damprig::core: what every damprig library shares and none owns: the error type and checks, the
# version for provenance, atomic result files with input checksums, unknown-key messages, and (private
# to the project) the RAII layer over the HDF5 C API that rig and dem write their files with.
# The version and the commit for provenance, stamped at every build (cmake/damprig_version.cmake):
# once at configure time, so that the file exists, and again before each build of the library.
set(_stamp_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp.in
  -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp -DPROJECT_VERSION=${PROJECT_VERSION})
execute_process(COMMAND ${CMAKE_COMMAND} ${_stamp_args} -P ${PROJECT_SOURCE_DIR}/cmake/damprig_version.cmake)
add_custom_target(damprig_version_stamp
  COMMAND ${CMAKE_COMMAND} ${_stamp_args} -P ${PROJECT_SOURCE_DIR}/cmake/damprig_version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "Stamping the commit into version.cpp" VERBATIM)

add_library(damprig_core
  src/config_keys.cpp
  src/error.cpp
  src/hdf5_file.cpp
  src/output_file.cpp
  src/parallel_jobs.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_library(damprig::core ALIAS damprig_core)
add_dependencies(damprig_core damprig_version_stamp)
set_target_properties(damprig_core PROPERTIES OUTPUT_NAME damprig_core EXPORT_NAME core)
target_include_directories(damprig_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(damprig_core PUBLIC cxx_std_20)
# OpenSSL (SHA-256) and HDF5 stay behind src/.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)
target_link_libraries(damprig_core PUBLIC Threads::Threads PRIVATE OpenSSL::Crypto HDF5::HDF5)
# src/hdf5_file.hpp is shared with rig and dem through this (build-tree only) folder.
set(DAMPRIG_CORE_PRIVATE_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src CACHE INTERNAL "damprig::core's private headers")
damprig_target_options(damprig_core)

install(TARGETS damprig_core EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
