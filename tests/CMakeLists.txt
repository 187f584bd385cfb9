include(${doctest_DIR}/doctest.cmake OPTIONAL RESULT_VARIABLE have_doctest_cmake)
if(NOT have_doctest_cmake)
  include(/usr/lib/cmake/doctest/doctest.cmake)
endif()

set(SEISPH_TEST_DEFS
  SEISPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEISPH_PLUGIN_DIR="${SEISPH_PLUGIN_OUTPUT_DIR}"
  SEISPH_FIXTURE_DIR="${CMAKE_CURRENT_BINARY_DIR}/fixtures"
  SEISPH_EXE="$<TARGET_FILE:seisph>")

add_library(seisph_test_main OBJECT test_main.cpp)
target_link_libraries(seisph_test_main PRIVATE doctest::doctest)

# seisph_add_test(<name> LABEL fast|slow SOURCES ...): one doctest executable, each TEST_CASE
# its own ctest test, labelled: `ctest -L fast` runs the suites that simulate little (unit,
# plugin, CLI, robustness, SDK: 40 s on 2 idle cores), `ctest -L slow` the verification
# and sweep suites; `make test` runs both.
function(seisph_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_LABEL MATCHES "^(fast|slow)$")
    message(FATAL_ERROR "seisph_add_test(${name}): LABEL fast or slow is required")
  endif()
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:seisph_test_main>)
  target_link_libraries(${name} PRIVATE seisph-app doctest::doctest Eigen3::Eigen ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE ${SEISPH_TEST_DEFS})
  add_dependencies(${name} linear_elastic drucker_prager mu_i rigid_wall clamp fixity free_field record harmonic ricker sweep synthetic seisph fixture_bad_api fixture_throwing fixture_not_a_plugin)
  if(SEISPH_BUILD_3D)
    add_dependencies(${name} fixture_wrong_dimension)
  endif()
  # One OpenMP thread per test: ctest runs tests side by side, and oversubscribed OpenMP
  # barriers cost 10x. Thread-count behaviour is tested explicitly where it matters.
  doctest_discover_tests(${name} TEST_PREFIX "${name}: " WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1" LABELS ${ARG_LABEL})
endfunction()

# The 3D verification set (issue 16 section 2): against seisph-core-3d and the plugins' 3D
# builds (seisph_<name>.3d.so, beside the 2D ones), and through the one seisph with 3D cases.
if(SEISPH_BUILD_3D)
  add_executable(verification3d_tests verification3d/test_3d.cpp $<TARGET_OBJECTS:seisph_test_main>)
  target_link_libraries(verification3d_tests PRIVATE seisph-app-3d doctest::doctest Eigen3::Eigen)
  target_compile_definitions(verification3d_tests PRIVATE ${SEISPH_TEST_DEFS})
  add_dependencies(verification3d_tests linear_elastic-3d rigid_wall-3d seisph fixture_bad_api
    fixture_throwing fixture_not_a_plugin)
  doctest_discover_tests(verification3d_tests TEST_PREFIX "verification3d_tests: "
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1" LABELS slow)
endif()

# Plugins that misbehave on purpose, for the loader tests.
foreach(fx bad_api throwing not_a_plugin)
  add_library(fixture_${fx} MODULE plugins/fixtures/${fx}.cpp)
  target_link_libraries(fixture_${fx} PRIVATE seisph::core)
  set_target_properties(fixture_${fx} PROPERTIES PREFIX "" OUTPUT_NAME "seisph_${fx}"
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixtures BUILD_RPATH "$ORIGIN/../../lib")
endforeach()
# A plugin built for 3D under a 2D file name (seisph_wrong_dimension.so), for the handshake
# test: the 2D loader must refuse it, naming both dimensions.
if(SEISPH_BUILD_3D)
  add_library(fixture_wrong_dimension MODULE plugins/fixtures/throwing.cpp)
  target_link_libraries(fixture_wrong_dimension PRIVATE seisph::core-3d)
  set_target_properties(fixture_wrong_dimension PROPERTIES PREFIX "" OUTPUT_NAME
    "seisph_wrong_dimension" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixtures/wrong
    BUILD_RPATH "$ORIGIN/../../../lib")
endif()

seisph_add_test(unit_tests LABEL fast SOURCES
  unit/test_kernel.cpp unit/test_neighbours.cpp unit/test_tensor.cpp unit/test_params.cpp
  unit/test_geometry.cpp unit/test_json.cpp unit/test_plot.cpp
  unit/test_limit_equilibrium.cpp unit/test_newmark.cpp unit/test_intensity.cpp unit/test_suite_stats.cpp
  unit/test_convergence.cpp unit/test_sph_terms.cpp unit/test_config.cpp unit/test_motion.cpp unit/test_checkpoint.cpp unit/test_output.cpp unit/test_engine.cpp unit/test_post.cpp
  unit/test_decomposition.cpp unit/test_csv.cpp LIBS PNG::PNG ZLIB::ZLIB)
seisph_add_test(plugin_tests LABEL fast SOURCES
  plugins/test_loader.cpp plugins/test_engine_phases.cpp
  ${PROJECT_SOURCE_DIR}/plugins/constitutive/linear_elastic/test_linear_elastic.cpp
  ${PROJECT_SOURCE_DIR}/plugins/constitutive/drucker_prager/test_drucker_prager.cpp
  ${PROJECT_SOURCE_DIR}/plugins/constitutive/mu_i/test_mu_i.cpp
  ${PROJECT_SOURCE_DIR}/plugins/boundary/rigid_wall/test_rigid_wall.cpp
  ${PROJECT_SOURCE_DIR}/plugins/boundary/clamp/test_clamp.cpp
  ${PROJECT_SOURCE_DIR}/plugins/ground_motion/record/test_record.cpp
  ${PROJECT_SOURCE_DIR}/plugins/ground_motion/harmonic/test_harmonic.cpp
  ${PROJECT_SOURCE_DIR}/plugins/ground_motion/ricker/test_ricker.cpp
  ${PROJECT_SOURCE_DIR}/plugins/ground_motion/sweep/test_sweep.cpp
  ${PROJECT_SOURCE_DIR}/plugins/ground_motion/synthetic/test_synthetic.cpp)
seisph_add_test(verification_tests LABEL slow SOURCES
  verification/test_geostatic.cpp verification/test_elastic_wave.cpp verification/test_soil.cpp verification/test_plate_spectrum.cpp
  verification/test_seismic.cpp verification/test_shaking_table.cpp verification/test_displacement_origin.cpp verification/test_damping.cpp
  verification/test_mu_i_collapse.cpp)
seisph_add_test(cli_tests LABEL fast SOURCES cli/test_cli.cpp cli/test_bench.cpp cli/test_post.cpp)
# seisph sweep: the quick slope study (about a minute on 2 cores), resume, bad study files.
seisph_add_test(sweep_tests LABEL slow SOURCES cli/test_sweep.cpp)
seisph_add_test(robustness_tests LABEL fast SOURCES cli/test_checkpoint.cpp cli/test_stress.cpp)
# seisph sweep --scheduler slurm (issue 21 s. 2) against a real Slurm: slurm_cluster.sh starts
# munged, slurmctld and slurmd on localhost (Debian's slurm-wlm and munge, in the Makefile's
# PACKAGES); the test fails, saying why, where they cannot start. 50-80 s on 2 cores.
seisph_add_test(slurm_tests LABEL slow SOURCES cli/test_slurm.cpp)

# The MPI layer under a real mpirun on 1, 2 and 4 ranks (issue 21 s. 1): mpi_check is the MPI
# program, mpi_tests the doctest cases that start it (Open MPI's mpirun, --oversubscribe).
if(SEISPH_WITH_MPI)
  add_executable(mpi_check mpi/mpi_check.cpp)
  target_link_libraries(mpi_check PRIVATE seisph-mpi)
  seisph_add_test(mpi_tests LABEL fast SOURCES mpi/test_mpi.cpp)
  target_compile_definitions(mpi_tests PRIVATE SEISPH_MPI_CHECK="$<TARGET_FILE:mpi_check>"
    SEISPH_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(mpi_tests mpi_check)
  if(SEISPH_BUILD_3D)
    target_compile_definitions(mpi_tests PRIVATE SEISPH_TEST_3D=1)
  endif()
endif()

# The out-of-tree plugin SDK (install, find_package(seisph), seisph_add_plugin, --plugin-path).
add_test(NAME "sdk: an out-of-tree plugin builds against the installed SDK and runs"
  COMMAND ${PROJECT_SOURCE_DIR}/tests/sdk/test_sdk.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties("sdk: an out-of-tree plugin builds against the installed SDK and runs"
  PROPERTIES LABELS fast)

add_test(NAME "test names: every doctest case runs under ctest (no ';' in a name)"
  COMMAND ${PROJECT_SOURCE_DIR}/tests/check_test_names.sh
    $<TARGET_FILE:unit_tests> $<TARGET_FILE:plugin_tests> $<TARGET_FILE:verification_tests>
    $<TARGET_FILE:cli_tests> $<TARGET_FILE:sweep_tests> $<TARGET_FILE:robustness_tests>
    $<TARGET_FILE:slurm_tests> $<$<BOOL:${SEISPH_BUILD_3D}>:$<TARGET_FILE:verification3d_tests>>
    $<$<BOOL:${SEISPH_WITH_MPI}>:$<TARGET_FILE:mpi_tests>>)
set_tests_properties("test names: every doctest case runs under ctest (no ';' in a name)"
  PROPERTIES LABELS fast)
