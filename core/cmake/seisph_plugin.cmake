# seisph_add_plugin(<name> SOURCES <files...> [OUTPUT_DIRECTORY <dir>] [DIMENSIONS 2 [3]])
# One plugin = one MODULE library per spatial dimension, named after its config name:
# seisph_<name>.so against the 2D core (target <name>) and seisph_<name>.3d.so against the 3D
# core (target <name>-3d), side by side; seisph finds the build of its case's dimension by that
# name on its plugin search path. Both are built by default where the 3D core is there
# (seisph::core-3d: in this tree with SEISPH_BUILD_3D, in an installed SDK built with it);
# DIMENSIONS 2 (or 3) builds one only. In this tree the libraries land where the executable
# looks (../lib/seisph/plugins); outside it, in OUTPUT_DIRECTORY (default: the build
# directory), to be passed with --plugin-path or SEISPH_PLUGIN_PATH.
function(seisph_add_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_DIRECTORY" "SOURCES;DIMENSIONS" ${ARGN})
  set(dims ${ARG_DIMENSIONS})
  if(NOT dims)
    set(dims 2)
    if(TARGET seisph::core-3d)
      list(APPEND dims 3)
    endif()
  endif()
  foreach(d IN LISTS dims)
    if(NOT d MATCHES "^[23]$")
      message(FATAL_ERROR "seisph_add_plugin(${name}): DIMENSIONS ${d}: 2 or 3")
    endif()
    if(d EQUAL 3 AND NOT TARGET seisph::core-3d)
      message(FATAL_ERROR "seisph_add_plugin(${name}): DIMENSIONS 3, but this seisph has no 3D "
        "core (seisph::core-3d; it was built with SEISPH_BUILD_3D=OFF)")
    endif()
  endforeach()
  set(out ${ARG_OUTPUT_DIRECTORY})
  if(NOT out)
    if(SEISPH_PLUGIN_OUTPUT_DIR)
      set(out ${SEISPH_PLUGIN_OUTPUT_DIR})
    else()
      set(out ${CMAKE_BINARY_DIR})
    endif()
  endif()
  foreach(d IN LISTS dims)
    if(d EQUAL 2)
      set(target ${name})
      set(core seisph::core)
      set(file "seisph_${name}")
    else()
      set(target ${name}-3d)
      set(core seisph::core-3d)
      set(file "seisph_${name}.3d")
    endif()
    add_library(${target} MODULE ${ARG_SOURCES})
    target_link_libraries(${target} PRIVATE ${core})
    set_target_properties(${target} PROPERTIES
      PREFIX "" OUTPUT_NAME "${file}"
      LIBRARY_OUTPUT_DIRECTORY ${out}
      CXX_VISIBILITY_PRESET hidden
      CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
      BUILD_RPATH "$ORIGIN/../.."
      INSTALL_RPATH "$ORIGIN/../..")
    if(SEISPH_PLUGIN_OUTPUT_DIR)  # in-tree plugins install next to the executable's lib/
      install(TARGETS ${target} LIBRARY DESTINATION lib/seisph/plugins)
    endif()
  endforeach()
endfunction()
