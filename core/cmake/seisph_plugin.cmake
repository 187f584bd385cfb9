# seisph_add_plugin(<name> SOURCES <files...> [OUTPUT_DIRECTORY <dir>])
# One plugin = one MODULE library named after its config name (seisph_<name>.so), which
# seisph finds by that name on its plugin search path. In this tree the library lands where
# the executable looks (../lib/seisph/plugins); outside it, in OUTPUT_DIRECTORY (default:
# the build directory), to be passed with --plugin-path or SEISPH_PLUGIN_PATH.
function(seisph_add_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE seisph::core)
  set(out ${ARG_OUTPUT_DIRECTORY})
  if(NOT out)
    if(SEISPH_PLUGIN_OUTPUT_DIR)
      set(out ${SEISPH_PLUGIN_OUTPUT_DIR})
    else()
      set(out ${CMAKE_BINARY_DIR})
    endif()
  endif()
  set_target_properties(${name} PROPERTIES
    PREFIX "" OUTPUT_NAME "seisph_${name}"
    LIBRARY_OUTPUT_DIRECTORY ${out}
    CXX_VISIBILITY_PRESET hidden
    CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
    BUILD_RPATH "$ORIGIN/../.."
    INSTALL_RPATH "$ORIGIN/../..")
  if(SEISPH_PLUGIN_OUTPUT_DIR)  # in-tree plugins install next to the executable's lib/
    install(TARGETS ${name} LIBRARY DESTINATION lib/seisph/plugins)
  endif()
  # In-tree, with the 3D instantiation on (SEISPH_BUILD_3D): the same plugin against
  # seisph-core-3d as ${name}-3d in build/3d/lib/seisph/plugins; built by default only when the
  # 3D tests need it (SEISPH_3D_PLUGINS), else with seisph-3d-all.
  if(SEISPH_BUILD_3D AND TARGET seisph-core-3d)
    if(name IN_LIST SEISPH_3D_PLUGINS)
      add_library(${name}-3d MODULE ${ARG_SOURCES})
    else()
      add_library(${name}-3d MODULE EXCLUDE_FROM_ALL ${ARG_SOURCES})
    endif()
    target_link_libraries(${name}-3d PRIVATE seisph-core-3d)
    set_target_properties(${name}-3d PROPERTIES
      PREFIX "" OUTPUT_NAME "seisph_${name}"
      LIBRARY_OUTPUT_DIRECTORY ${SEISPH_3D_DIR}/lib/seisph/plugins
      CXX_VISIBILITY_PRESET hidden
      CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
      BUILD_RPATH "$ORIGIN/../..")
    add_dependencies(seisph-3d-all ${name}-3d)
  endif()
endfunction()
