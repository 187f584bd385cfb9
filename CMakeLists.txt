cmake_minimum_required(VERSION 3.20)
project(seisph VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the tests simulate, and an unoptimised SPH step is 10-30x slower.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SEISPH_BUILD_TESTS "Build the doctest suites" ON)
# Issue 22: code for this machine's CPU (AVX2/AVX-512 where it has them). Faster here, not
# portable to an older CPU; the default build stays portable (x86-64 baseline).
option(SEISPH_NATIVE "Compile for this machine's CPU (-march=native)" OFF)
option(SEISPH_BUILD_FUZZ "Build the libFuzzer targets in tests/fuzz/ (clang only; make fuzz)" OFF)
# Issue 16 section 2: one seisph for 2D and 3D ([case] dimension). The build makes the core,
# the command line and every plugin for both dimensions (lib/libseisph-core.so and
# libseisph-core-3d.so; plugins seisph_<name>.so and seisph_<name>.3d.so) and the 3D
# verification tests; -DSEISPH_BUILD_3D=OFF builds 2D only (a 3D case is then refused).
option(SEISPH_BUILD_3D "Also build the 3D core, command line, plugins and tests" ON)
if(DEFINED SEISPH_DIM AND NOT SEISPH_DIM EQUAL 2)
  message(FATAL_ERROR "SEISPH_DIM is gone: one build runs 2D and 3D cases ([case] dimension = 3); "
    "drop -DSEISPH_DIM (and use -DSEISPH_BUILD_3D=OFF for a 2D-only build)")
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options filesystem)
find_package(tomlplusplus REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PNG REQUIRED)  # the tests read the figures back with an independent decoder
find_package(ZLIB REQUIRED)  # crc32 of the checkpoints; the tests inflate the PDF figures' streams
# The figures (core/src/plot.cpp): Cairo draws them, writes the PNG and the PDF beside it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED cairo cairo-pdf cairo-png)
find_package(nlohmann_json 3 REQUIRED)  # the JSON reader (core/src/json.cpp only)
# Issue 21: the MPI layer of the domain decomposition (libseisph-mpi, core/src/mpi_comm.cpp) and
# its mpirun tests (tests/mpi). ON when CMake finds MPI; a build without MPI builds and runs as
# before (the decomposition itself, seisph/decomposition.hpp, needs no MPI). AUTO decides at each
# configure, so a build directory made before MPI was installed picks it up.
set(SEISPH_MPI AUTO CACHE STRING "The MPI layer (libseisph-mpi) and its mpirun tests: AUTO (when MPI is found), ON, OFF")
set_property(CACHE SEISPH_MPI PROPERTY STRINGS AUTO ON OFF)
if(SEISPH_MPI STREQUAL "AUTO")
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(SEISPH_WITH_MPI ON)
  else()
    set(SEISPH_WITH_MPI OFF)
  endif()
elseif(SEISPH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "SEISPH_MPI is ON but CMake found no MPI (Debian: libopenmpi-dev openmpi-bin)")
  endif()
  set(SEISPH_WITH_MPI ON)
else()
  set(SEISPH_WITH_MPI OFF)
endif()
message(STATUS "seisph: MPI layer (SEISPH_MPI=${SEISPH_MPI}): ${SEISPH_WITH_MPI}")

# Build-tree layout mirrors the install layout so that the executable finds
# its plugins at ../lib/seisph/plugins in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(SEISPH_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/seisph/plugins)

add_compile_options(-Wall -Wextra)
if(SEISPH_NATIVE)
  add_compile_options(-march=native)
endif()

include(GNUInstallDirs)
include(core/cmake/seisph_plugin.cmake)

add_subdirectory(core)
add_subdirectory(plugins)

if(SEISPH_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  add_subdirectory(tests)
endif()

if(SEISPH_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
