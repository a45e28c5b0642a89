find_package(GTest REQUIRED)
include(GoogleTest)

# Support library: tolerances, data paths and the synthetic-signal generators (ground truth that does
# not come from the code under test).
add_library(damprig_test_support STATIC support/synthetic_signals.cpp support/process.cpp)
target_include_directories(damprig_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(damprig_test_support PUBLIC GTest::gtest)
target_compile_definitions(damprig_test_support PUBLIC
  DAMPRIG_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  DAMPRIG_EXECUTABLE="$<TARGET_FILE:damprig>")
damprig_target_options(damprig_test_support)

# damprig_add_test(NAME SOURCES ... [LIBRARIES ...] [LABELS ...] [SLOW FILTER]): one test executable
# per module; the tests that the GoogleTest filter SLOW matches (long DEM runs) are labelled slow
# instead, so that the sanitizer pass (-LE slow) leaves them to the strict pass.
function(damprig_add_test name)
  cmake_parse_arguments(ARG "" "SLOW" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE damprig_test_support GTest::gtest_main ${ARG_LIBRARIES})
  damprig_target_options(${name})
  if(ARG_SLOW)
    gtest_discover_tests(${name} TEST_FILTER "-${ARG_SLOW}" PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
    gtest_discover_tests(${name} TEST_FILTER "${ARG_SLOW}" PROPERTIES LABELS "slow" DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

damprig_add_test(analytic_signal_test SOURCES reduce/analytic_signal_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(zero_phase_filter_test SOURCES reduce/zero_phase_filter_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(spectrum_test SOURCES reduce/spectrum_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(rotation_lines_test SOURCES reduce/rotation_lines_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(hvd_test SOURCES reduce/hvd_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(freevib_test SOURCES reduce/freevib_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(log_decrement_test SOURCES reduce/log_decrement_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(viscous_decay_fit_test SOURCES reduce/viscous_decay_fit_test.cpp
  LIBRARIES damprig::reduce Ceres::ceres)
target_include_directories(viscous_decay_fit_test PRIVATE ${PROJECT_SOURCE_DIR}/libreduce/src)
damprig_add_test(free_decay_test SOURCES reduce/free_decay_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(decay_cycles_test SOURCES reduce/decay_cycles_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(dimensionless_groups_test SOURCES reduce/dimensionless_groups_test.cpp
  LIBRARIES damprig::reduce)
damprig_add_test(signal_table_test SOURCES reduce/signal_table_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(unit_scale_test SOURCES reduce/unit_scale_test.cpp LIBRARIES damprig::reduce)
damprig_add_test(output_file_test SOURCES core/output_file_test.cpp LIBRARIES damprig::core)
damprig_add_test(config_keys_test SOURCES core/config_keys_test.cpp LIBRARIES damprig::core)
damprig_add_test(parallel_jobs_test SOURCES core/parallel_jobs_test.cpp LIBRARIES damprig::core)
damprig_add_test(cli_test SOURCES tools/cli_test.cpp
  LIBRARIES damprig::reduce nlohmann_json::nlohmann_json LABELS "cli")
add_dependencies(cli_test damprig)

damprig_add_test(beam_model_test SOURCES rig/beam_model_test.cpp LIBRARIES damprig::rig)
damprig_add_test(recording_test SOURCES rig/recording_test.cpp LIBRARIES damprig::rig damprig_test_hdf5)
damprig_add_test(strain_calibration_test SOURCES rig/strain_calibration_test.cpp LIBRARIES damprig::rig)
damprig_add_test(tacho_test SOURCES rig/tacho_test.cpp LIBRARIES damprig::rig)
damprig_add_test(reduction_test SOURCES rig/reduction_test.cpp LIBRARIES damprig::rig)
damprig_add_test(segmentation_test SOURCES rig/segmentation_test.cpp LIBRARIES damprig::rig)
damprig_add_test(campaign_test SOURCES rig/campaign_test.cpp LIBRARIES damprig::rig)
damprig_add_test(damping_zones_test SOURCES rig/damping_zones_test.cpp LIBRARIES damprig::rig)
damprig_add_test(gnuplot_plots_test SOURCES rig/gnuplot_plots_test.cpp LIBRARIES damprig::rig)
damprig_add_test(campaign_report_test SOURCES rig/campaign_report_test.cpp LIBRARIES damprig::rig nlohmann_json::nlohmann_json)
damprig_add_test(results_test SOURCES rig/results_test.cpp LIBRARIES damprig::rig)
damprig_add_test(system_characterization_test SOURCES rig/system_characterization_test.cpp LIBRARIES damprig::rig)
damprig_add_test(virtual_rig_test SOURCES rig/virtual_rig_test.cpp LIBRARIES damprig::rig)
# The MATLAB import test writes its .mat files with matio itself (and with HDF5, as h5py does).
damprig_add_test(daq_import_test SOURCES rig/daq_import_test.cpp LIBRARIES damprig::rig PkgConfig::MATIO HDF5::HDF5)
damprig_add_test(rig_cli_test SOURCES tools/rig_cli_test.cpp
  LIBRARIES damprig::rig nlohmann_json::nlohmann_json LABELS "cli")
add_dependencies(rig_cli_test damprig)
damprig_add_test(dem_simulation_test SOURCES dem/simulation_test.cpp LIBRARIES damprig::dem)
damprig_add_test(dem_contact_law_test SOURCES dem/contact_law_test.cpp LIBRARIES damprig::dem)
damprig_add_test(dem_neighbour_list_test SOURCES dem/neighbour_list_test.cpp LIBRARIES damprig::dem)
damprig_add_test(dem_diagnostics_test SOURCES dem/diagnostics_test.cpp LIBRARIES damprig::dem)
damprig_add_test(dem_container_motion_test SOURCES dem/container_motion_test.cpp LIBRARIES damprig::dem)
# Long DEM runs (a poured bed): label slow, kept out of the sanitizer pass.
damprig_add_test(dem_case_test SOURCES dem/dem_case_test.cpp LIBRARIES damprig::dem LABELS "slow")
damprig_add_test(dem_rotating_frame_test SOURCES dem/rotating_frame_test.cpp LIBRARIES damprig::dem)
damprig_add_test(dem_procedure_test SOURCES dem/procedure_test.cpp LIBRARIES damprig::dem)
# The DEM CLI test reads RUN.h5 with the HDF5 C API itself, not through the code under test; the
# bed-state test writes a file that is not a bed with it.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(damprig_test_hdf5 STATIC support/hdf5_peek.cpp)
target_link_libraries(damprig_test_hdf5 PUBLIC damprig_test_support HDF5::HDF5)
damprig_target_options(damprig_test_hdf5)
# The restart test and the twin experiment run 95 s and 103 s under the sanitizers (a third of that
# pass); the other bed-state and calibration tests take the same restore and fit paths there.
damprig_add_test(dem_bed_state_test SOURCES dem/bed_state_test.cpp LIBRARIES damprig::dem HDF5::HDF5
  SLOW "BedState.RestoreAndContinueGivesTheBitsOfAnUninterruptedRun")
damprig_add_test(dem_cli_test SOURCES tools/dem_cli_test.cpp LIBRARIES nlohmann_json::nlohmann_json damprig_test_hdf5
  LABELS "cli")
add_dependencies(dem_cli_test damprig)

# Where the DEM meets the rig's formats (dem_recording).
damprig_add_test(dem_recording_run_recording_test SOURCES dem_recording/run_recording_test.cpp
  LIBRARIES damprig::dem_recording)
damprig_add_test(dem_recording_dem_campaign_test SOURCES dem_recording/dem_campaign_test.cpp
  LIBRARIES damprig::dem_recording damprig_test_support)

# The calibration (dem_fit): the config file, the amplitude bins, and the twin experiment.
damprig_add_test(dem_fit_config_test SOURCES dem_fit/fit_config_test.cpp LIBRARIES damprig::dem_fit)
damprig_add_test(dem_fit_damping_curve_test SOURCES dem_fit/damping_curve_test.cpp LIBRARIES damprig::dem_fit)
damprig_add_test(dem_fit_emulator_test SOURCES dem_fit/emulator_test.cpp LIBRARIES damprig::dem_fit)
damprig_add_test(dem_fit_posterior_test SOURCES dem_fit/posterior_test.cpp LIBRARIES damprig::dem_fit)
damprig_add_test(dem_fit_calibration_test SOURCES dem_fit/calibration_test.cpp LIBRARIES damprig::dem_fit
  SLOW "Calibration.TwinExperimentsRecoverTheRestitutionWithinTheir95PercentIntervals")
damprig_add_test(dem_fit_cli_test SOURCES tools/dem_fit_cli_test.cpp LIBRARIES nlohmann_json::nlohmann_json damprig_test_hdf5
  LABELS "cli")
add_dependencies(dem_fit_cli_test damprig)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_compile_definitions(dem_fit_cli_test PRIVATE DAMPRIG_HAVE_MPI=1)  # damprig runs under mpirun
endif()

# The sample campaign's report in headless Chromium, checked against RESULTS.h5 (skipped where
# Chromium is not installed).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# It reads RESULTS.h5 with h5py, which Debian's python3-h5py gives the system's interpreter (a
# python3 earlier on PATH may lack it).
find_program(DAMPRIG_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DAMPRIG_DEBIAN_PYTHON)
  set(DAMPRIG_DEBIAN_PYTHON ${Python3_EXECUTABLE})
endif()
add_test(NAME Report.LoadsInChromiumWithEveryNumberOfTheResults
  COMMAND ${DAMPRIG_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/report_in_chromium.py
    $<TARGET_FILE:damprig> ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/report_in_chromium)
set_tests_properties(Report.LoadsInChromiumWithEveryNumberOfTheResults PROPERTIES
  LABELS "cli" SKIP_RETURN_CODE 77 TIMEOUT 600)

# The outputs README.md and docs/ show, against what the demos print, and the DEM sample
# campaign's report with the calibration in headless Chromium (slow: the calibration demo fits the
# DEM sample campaign).
add_test(NAME DocumentedOutputs.MatchWhatTheDemosPrint
  COMMAND bash -c "rm -rf \"$1\" && mkdir -p \"$1\" && bash \"$2/data/campaign/demo.sh\" \"$3\" \"$1/demo\" > /dev/null && bash \"$2/data/dem-campaign/demo.sh\" \"$3\" \"$1/dem-demo\" > /dev/null && \"$4\" \"$2/tests/docs/check_documented_outputs.py\" \"$2\" \"$1\" && { \"$5\" \"$2/tests/tools/report_in_chromium.py\" --report \"$1/dem-demo/report\" \"$1/dem-demo/results.h5\" summary zones curves decays system calibration prediction provenance; status=$?; [ $status -eq 0 ] || [ $status -eq 77 ]; }"
    _ ${CMAKE_CURRENT_BINARY_DIR}/documented_outputs ${PROJECT_SOURCE_DIR} $<TARGET_FILE:damprig> ${Python3_EXECUTABLE} ${DAMPRIG_DEBIAN_PYTHON})
set_tests_properties(DocumentedOutputs.MatchWhatTheDemosPrint PROPERTIES LABELS "slow" TIMEOUT 1500)
