# An out-of-tree seisph plugin, built against an installed seisph:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/seisph/install
#   cmake --build build
#   seisph run case.toml --plugin-path build
#   seisph run case_3d.toml --plugin-path build      # the same plugin's 3D build
# seisph_add_plugin builds each plugin for 2D (seisph_<name>.so) and, where the installed seisph
# has the 3D core, for 3D (seisph_<name>.3d.so); DIMENSIONS 2 builds the 2D one only.
cmake_minimum_required(VERSION 3.20)
project(seisph_example_plugin LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(seisph REQUIRED)
seisph_add_plugin(tresca SOURCES tresca.cpp)
# a boundary plugin: the lifting gate of a collapse experiment (gate_case.toml)
seisph_add_plugin(gate SOURCES gate.cpp)
