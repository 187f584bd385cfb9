# Two libraries per dimension (issue 19 section 2):
# - the SDK, libseisph-core: particles, parameters, the plugin registry, the engine and what it
#   stands on (kernels, neighbour search, walls, ground-motion records, checkpoints). Plugins
#   and find_package(seisph) users link it, and nothing more.
# - the application, libseisph-app: case files (TOML), outputs, post-processing, figures,
#   studies, benchmarks. The command line links it.
set(SEISPH_CORE_SOURCES
  src/case.cpp
  src/checkpoint.cpp
  src/csv.cpp
  src/decomposition.cpp
  src/engine.cpp
  src/engine_plan.cpp
  src/engine_ranks.cpp
  src/engine_setup.cpp
  src/engine_state.cpp
  src/geometry.cpp
  src/initial_conditions.cpp
  src/kernel.cpp
  src/motion.cpp
  src/neighbours.cpp
  src/params.cpp
  src/particles.cpp
  src/registry.cpp
  src/wall.cpp)
set(SEISPH_APP_SOURCES
  src/bench.cpp
  src/config.cpp
  src/config_reader.cpp
  src/convergence.cpp
  src/intensity.cpp
  src/json.cpp
  src/limit_equilibrium.cpp
  src/memory.cpp
  src/newmark.cpp
  src/output.cpp
  src/plot.cpp
  src/post.cpp
  src/post/common.cpp
  src/post/input_motion.cpp
  src/post/limit_equilibrium.cpp
  src/post/metrics.cpp
  src/post/monitor_motion.cpp
  src/post/slip_surface.cpp
  src/post/toe_runout.cpp
  src/roofline.cpp
  src/schema.cpp
  src/suite_stats.cpp
  src/sweep.cpp
  src/verify.cpp)
# Only the figures (plot.cpp) see Cairo's headers: the public headers do not.
set_source_files_properties(src/plot.cpp PROPERTIES INCLUDE_DIRECTORIES "${CAIRO_INCLUDE_DIRS}")
# One core library per spatial dimension (issue 16 section 2): the same sources with
# SEISPH_DIM=2 (libseisph-core.so) and SEISPH_DIM=3 (libseisph-core-3d.so, with
# SEISPH_BUILD_3D), side by side in lib/. A process loads one of them (the seisph executable
# picks it by the case's [case] dimension, cli/front/seisph.cpp).
function(seisph_add_core target dim output)
  add_library(${target} SHARED ${SEISPH_CORE_SOURCES})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_compile_definitions(${target} PUBLIC SEISPH_DIM=${dim})
  target_link_libraries(${target}
    PUBLIC OpenMP::OpenMP_CXX
    PRIVATE Boost::filesystem ZLIB::ZLIB Eigen3::Eigen ${CMAKE_DL_LIBS})
  # Every symbol the SDK needs is in the SDK: a plugin links this library alone.
  target_link_options(${target} PRIVATE -Wl,--no-undefined)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output})
endfunction()

# The application library of one dimension, on that dimension's core.
function(seisph_add_app target core output)
  add_library(${target} SHARED ${SEISPH_APP_SOURCES})
  target_link_libraries(${target}
    PUBLIC ${core}
    PRIVATE tomlplusplus::tomlplusplus Boost::filesystem ${CAIRO_LINK_LIBRARIES} ZLIB::ZLIB
    nlohmann_json::nlohmann_json Eigen3::Eigen)
  target_link_options(${target} PRIVATE -Wl,--no-undefined)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output}
    BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
endfunction()

# The command line of one dimension (every cli/*.cpp, cli/entry.cpp's seisph_cli_main) as a
# library against that dimension's core; the seisph executable loads one of them.
file(GLOB SEISPH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
# With MPI (SEISPH_MPI) each CLI library carries the MPI layer itself (mpi_comm.cpp against its
# own core: libseisph-mpi is built against the 2D core only) for `mpirun -np N seisph run`.
function(seisph_add_cli target core output)
  if(SEISPH_WITH_MPI)
    add_library(${target} SHARED ${SEISPH_CLI_SOURCES} cli/mpi/rank_comm.cpp src/mpi_comm.cpp)
    target_link_libraries(${target} PRIVATE MPI::MPI_CXX)
  else()
    add_library(${target} SHARED ${SEISPH_CLI_SOURCES} cli/mpi/no_mpi.cpp)
  endif()
  target_link_libraries(${target} PRIVATE ${core} Boost::program_options)
  # What this build holds, for `seisph --version`.
  target_compile_definitions(${target} PRIVATE SEISPH_HAS_3D=$<BOOL:${SEISPH_BUILD_3D}>
    SEISPH_HAS_MPI=$<BOOL:${SEISPH_WITH_MPI}> SEISPH_HAS_NATIVE=$<BOOL:${SEISPH_NATIVE}>)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output}
    CXX_VISIBILITY_PRESET hidden BUILD_RPATH "$ORIGIN" INSTALL_RPATH "$ORIGIN")
endfunction()

seisph_add_core(seisph-core 2 seisph-core)
add_library(seisph::core ALIAS seisph-core)
seisph_add_app(seisph-app seisph-core seisph-app)
add_library(seisph::app ALIAS seisph-app)
seisph_add_cli(seisph-cli seisph-app seisph-cli)
if(SEISPH_BUILD_3D)
  seisph_add_core(seisph-core-3d 3 seisph-core-3d)
  add_library(seisph::core-3d ALIAS seisph-core-3d)
  seisph_add_app(seisph-app-3d seisph-core-3d seisph-app-3d)
  add_library(seisph::app-3d ALIAS seisph-app-3d)
  seisph_add_cli(seisph-cli-3d seisph-app-3d seisph-cli-3d)
endif()

# The MPI layer (SEISPH_MPI): ghost exchange, migration, global reductions, as a library for
# tests/mpi/mpi_check (the CLI libraries compile mpi_comm.cpp in themselves), so not installed.
if(SEISPH_WITH_MPI)
  add_library(seisph-mpi SHARED src/mpi_comm.cpp)
  target_link_libraries(seisph-mpi PUBLIC seisph-core MPI::MPI_CXX)
endif()

# One executable for both dimensions: it loads ../lib/libseisph-cli.so or libseisph-cli-3d.so.
add_executable(seisph cli/front/seisph.cpp)
target_link_libraries(seisph PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(seisph seisph-cli)
if(SEISPH_BUILD_3D)
  add_dependencies(seisph seisph-cli-3d)
endif()

# ---- install: the CLI, the core library, the public headers (the plugin SDK) and a CMake
# package, so that plugins can be built outside this tree:
#   find_package(seisph REQUIRED)
#   seisph_add_plugin(my_model SOURCES my_model.cpp)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(seisph-core PROPERTIES EXPORT_NAME core)
install(TARGETS seisph-core EXPORT seisphTargets
  LIBRARY DESTINATION lib
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS seisph-app seisph-cli LIBRARY DESTINATION lib)
if(SEISPH_BUILD_3D)
  set_target_properties(seisph-core-3d PROPERTIES EXPORT_NAME core-3d)
  install(TARGETS seisph-core-3d EXPORT seisphTargets
    LIBRARY DESTINATION lib
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS seisph-app-3d seisph-cli-3d LIBRARY DESTINATION lib)
endif()
install(TARGETS seisph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/seisph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(SEISPH_CMAKE_DIR lib/cmake/seisph)
install(EXPORT seisphTargets NAMESPACE seisph:: DESTINATION ${SEISPH_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/core/cmake/seisphConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/seisphConfig.cmake INSTALL_DESTINATION ${SEISPH_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/seisphConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/seisphConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/seisphConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/core/cmake/seisph_plugin.cmake DESTINATION ${SEISPH_CMAKE_DIR})
