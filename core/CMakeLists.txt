set(SEISPH_CORE_SOURCES
  src/bench.cpp
  src/checkpoint.cpp
  src/config.cpp
  src/config_reader.cpp
  src/convergence.cpp
  src/csv.cpp
  src/decomposition.cpp
  src/engine.cpp
  src/engine_plan.cpp
  src/engine_setup.cpp
  src/engine_state.cpp
  src/geometry.cpp
  src/initial_conditions.cpp
  src/intensity.cpp
  src/json.cpp
  src/kernel.cpp
  src/limit_equilibrium.cpp
  src/memory.cpp
  src/motion.cpp
  src/neighbours.cpp
  src/newmark.cpp
  src/output.cpp
  src/params.cpp
  src/particles.cpp
  src/plot.cpp
  src/post.cpp
  src/post/common.cpp
  src/post/input_motion.cpp
  src/post/limit_equilibrium.cpp
  src/post/metrics.cpp
  src/post/monitor_motion.cpp
  src/post/slip_surface.cpp
  src/post/toe_runout.cpp
  src/registry.cpp
  src/suite_stats.cpp
  src/sweep.cpp
  src/verify.cpp
  src/wall.cpp)
add_library(seisph-core SHARED ${SEISPH_CORE_SOURCES})
add_library(seisph::core ALIAS seisph-core)
target_include_directories(seisph-core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_definitions(seisph-core PUBLIC SEISPH_DIM=${SEISPH_DIM})
target_link_libraries(seisph-core
  PUBLIC OpenMP::OpenMP_CXX
  PRIVATE tomlplusplus::tomlplusplus Boost::filesystem PNG::PNG ZLIB::ZLIB nlohmann_json::nlohmann_json Eigen3::Eigen ${CMAKE_DL_LIBS})
set_target_properties(seisph-core PROPERTIES OUTPUT_NAME seisph-core)

# The MPI layer (SEISPH_MPI): ghost exchange, migration, global reductions. Not yet used by the
# engine or the CLI, so not installed.
if(SEISPH_WITH_MPI)
  add_library(seisph-mpi SHARED src/mpi_comm.cpp)
  target_link_libraries(seisph-mpi PUBLIC seisph-core MPI::MPI_CXX)
endif()

# One file per command (cli/cmd_<name>.cpp registers itself); new commands need no edit here.
file(GLOB SEISPH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(seisph ${SEISPH_CLI_SOURCES})
target_link_libraries(seisph PRIVATE seisph-core Boost::program_options)
set_target_properties(seisph PROPERTIES BUILD_RPATH "$ORIGIN/../lib" INSTALL_RPATH "$ORIGIN/../lib")

# The 3D instantiation beside the 2D one (SEISPH_BUILD_3D, top-level CMakeLists.txt): the same
# sources with SEISPH_DIM=3 in build/3d/lib (same library name, own directory), the CLI as
# build/3d/bin/seisph (on request: seisph-3d-all), which finds the 3D plugins at
# ../lib/seisph/plugins as the 2D one does. Not installed.
if(SEISPH_BUILD_3D)
  add_library(seisph-core-3d SHARED ${SEISPH_CORE_SOURCES})
  target_include_directories(seisph-core-3d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_definitions(seisph-core-3d PUBLIC SEISPH_DIM=3)
  target_link_libraries(seisph-core-3d
    PUBLIC OpenMP::OpenMP_CXX
    PRIVATE tomlplusplus::tomlplusplus Boost::filesystem PNG::PNG ZLIB::ZLIB nlohmann_json::nlohmann_json Eigen3::Eigen ${CMAKE_DL_LIBS})
  set_target_properties(seisph-core-3d PROPERTIES OUTPUT_NAME seisph-core
    LIBRARY_OUTPUT_DIRECTORY ${SEISPH_3D_DIR}/lib)
  add_executable(seisph-3d EXCLUDE_FROM_ALL ${SEISPH_CLI_SOURCES})
  target_link_libraries(seisph-3d PRIVATE seisph-core-3d Boost::program_options)
  set_target_properties(seisph-3d PROPERTIES OUTPUT_NAME seisph
    RUNTIME_OUTPUT_DIRECTORY ${SEISPH_3D_DIR}/bin BUILD_RPATH "$ORIGIN/../lib")
  add_dependencies(seisph-3d-all seisph-3d)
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
