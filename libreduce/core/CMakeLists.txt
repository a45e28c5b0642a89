# damprig::core: what every damprig library shares and none owns: the error type and checks, the
# version for provenance, atomic result files with input checksums, unknown-key messages.
configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_library(damprig_core
  src/config_keys.cpp
  src/error.cpp
  src/output_file.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_library(damprig::core ALIAS damprig_core)
set_target_properties(damprig_core PROPERTIES OUTPUT_NAME damprig_core EXPORT_NAME core)
target_include_directories(damprig_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(damprig_core PUBLIC cxx_std_20)
# OpenSSL (SHA-256) stays behind src/.
target_link_libraries(damprig_core PRIVATE OpenSSL::Crypto)
damprig_target_options(damprig_core)

install(TARGETS damprig_core EXPORT damprigTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
