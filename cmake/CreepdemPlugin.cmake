# creepdem_add_plugin(<name> SOURCES <files...> [OUTPUT_DIRECTORY <dir>])
#
# Builds a plugin library libcreepdem_<name>.so (the loader scans for that name) that exports only its
# entry point, and installs it into <prefix>/lib/creepdem/plugins, where an installed creepdem looks
# (<exe dir>/../lib/creepdem/plugins, see default_plugin_dirs()).
# In the creepdem tree the library goes to the build's plugins/ folder; out of tree (after
# find_package(creepdem)) to the current binary folder. With OUTPUT_DIRECTORY it goes there and is NOT
# installed: that is for test fixtures, which must stay out of every real plugin folder.
include_guard(GLOBAL)

# The install destinations below (and the creepdem executable's) need GNUInstallDirs; this file is
# included before any subdirectory, so including it here keeps every install() rule inside the prefix.
include(GNUInstallDirs)

# Fixed "lib", not CMAKE_INSTALL_LIBDIR: the loader looks in <prefix>/lib/creepdem/plugins whatever the
# platform's library folder is called.
set(CREEPDEM_INSTALL_PLUGIN_DIR "lib/creepdem/plugins" CACHE STRING
    "Plugin folder relative to the install prefix (where an installed creepdem looks)")

function(creepdem_add_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "creepdem_add_plugin(${name}): no SOURCES given")
  endif()
  set(target creepdem_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  set_property(GLOBAL APPEND PROPERTY CREEPDEM_PLUGIN_TARGETS ${target})
  if(TARGET creepdem_plugin_sdk)  # in the creepdem tree
    target_link_libraries(${target} PRIVATE creepdem_plugin_sdk)
  else()                          # out of tree, from the installed package
    target_link_libraries(${target} PRIVATE creepdem::creepdem_plugin_sdk)
  endif()
  if(TARGET creepdem_warnings)
    target_link_libraries(${target} PRIVATE creepdem_warnings)
  endif()
  set_target_properties(${target} PROPERTIES PREFIX "lib" OUTPUT_NAME "creepdem_${name}"
                        CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                        CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON)
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
    return()
  elseif(DEFINED CREEPDEM_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CREEPDEM_PLUGIN_OUTPUT_DIR})
  else()
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endif()
  install(TARGETS ${target} LIBRARY DESTINATION ${CREEPDEM_INSTALL_PLUGIN_DIR})
endfunction()
