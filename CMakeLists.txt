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
find_package(PNG REQUIRED)

# Build-tree layout mirrors the install layout so that the executable finds
# its plugins at ../lib/seisph/plugins in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(SEISPH_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/seisph/plugins)

add_compile_options(-Wall -Wextra)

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
