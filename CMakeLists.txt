cmake_minimum_required(VERSION 3.25)
# C is enabled only because FindHDF5 probes the HDF5 C compiler wrapper with a C test file.
project(damprig VERSION 0.1.0 DESCRIPTION "Particle-damper test-rig toolkit" LANGUAGES C CXX)

# Targets only: no global flags. Warnings and sanitizers are opt-in per target (cmake/damprig_options.cmake).
option(DAMPRIG_WARNINGS_AS_ERRORS "Turn compiler warnings into errors (CI turns this on)" OFF)
option(DAMPRIG_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(DAMPRIG_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(DAMPRIG_BUILD_BENCH "Build the Google Benchmark programs in bench/" ${PROJECT_IS_TOP_LEVEL})
option(DAMPRIG_NATIVE_ARCH
  "Compile for this machine's processor (-march=native: AVX2 where it has it): a faster DEM, the same numbers, a binary for this processor only"
  OFF)
option(DAMPRIG_SIMD_DISPATCH
  "Compile the DEM step's hot functions for any x86-64 and for AVX2 (x86-64-v3), chosen at load time: the same numbers either way"
  ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/damprig_options.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(Ceres REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(libreduce)
add_subdirectory(rig)
add_subdirectory(dem)
add_subdirectory(tools)

if(DAMPRIG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DAMPRIG_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ is not built")
  endif()
endif()

# Install and export so that find_package(damprig) works for a consumer.
include(CMakePackageConfigHelpers)
install(EXPORT damprigTargets NAMESPACE damprig:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/damprig)
configure_package_config_file(cmake/damprigConfig.cmake.in
  ${PROJECT_BINARY_DIR}/damprigConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/damprig)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/damprigConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/damprigConfig.cmake ${PROJECT_BINARY_DIR}/damprigConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/damprig)

# The README's demos: they build the damprig executable alone (not the tests) and run it on the
# sample campaigns; their outputs land in build/demo and build/dem-demo.
add_custom_target(demo
  COMMAND bash ${PROJECT_SOURCE_DIR}/data/campaign/demo.sh $<TARGET_FILE:damprig> ${PROJECT_BINARY_DIR}/demo
  DEPENDS damprig USES_TERMINAL VERBATIM)
add_custom_target(dem-demo
  COMMAND bash ${PROJECT_SOURCE_DIR}/data/dem-campaign/demo.sh $<TARGET_FILE:damprig> ${PROJECT_BINARY_DIR}/dem-demo
  DEPENDS damprig USES_TERMINAL VERBATIM)
