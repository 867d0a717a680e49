# CTest script (cmake -P): an installed creepdem is enough to build a contact plugin out of tree, and the
# installed command line loads it. Steps, all inside WORK_DIR (under the build tree):
#   1. cmake --install BUILD_DIR --prefix WORK_DIR/prefix; every installed file must land in the prefix;
#   2. configure and build examples/contact_plugin_out_of_tree with only -DCMAKE_PREFIX_PATH=prefix;
#   3. prefix/bin/creepdem --plugin-path WORK_DIR/example plugins --json must list example_hertz (from the
#      example's build) and linear (from the installed plugin folder), and report no problem with either.
# Arguments: -DBUILD_DIR= -DSOURCE_DIR= -DWORK_DIR= -DGENERATOR= -DCXX_COMPILER=
cmake_minimum_required(VERSION 3.22)  # policies (IN_LIST, string(JSON) needs 3.19)
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "out_of_tree.cmake needs -D${var}=...")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
set(example_build "${WORK_DIR}/example")

# 1. Install.
run("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
file(STRINGS "${BUILD_DIR}/install_manifest.txt" installed)
foreach(f ${installed})
  string(FIND "${f}" "${prefix}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "cmake --install wrote outside the prefix ${prefix}: ${f}")
  endif()
endforeach()
foreach(f include/creepdem/plugin_abi.h include/creepdem/plugin_helper.hpp lib/cmake/creepdem/creepdemConfig.cmake
          lib/cmake/creepdem/CreepdemPlugin.cmake bin/creepdem lib/creepdem/plugins/libcreepdem_linear.so)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "cmake --install did not install ${f} into ${prefix}")
  endif()
endforeach()

# 2. Configure and build the example against the installed package only. Warnings are errors: the
# installed headers must compile cleanly in someone else's project.
run("configuring the example" ${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/contact_plugin_out_of_tree"
    -B "${example_build}" -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_CXX_FLAGS=-Wall -Wextra -Wpedantic -Werror")
run("building the example" ${CMAKE_COMMAND} --build "${example_build}")
set(lib "${example_build}/libcreepdem_example_hertz.so")
if(NOT EXISTS "${lib}")
  message(FATAL_ERROR "the example build made no ${lib}")
endif()

# 3. The installed creepdem lists it.
run("creepdem plugins" "${prefix}/bin/creepdem" --plugin-path "${example_build}" plugins --json)
set(json "${run_output}")
string(JSON count ERROR_VARIABLE bad LENGTH "${json}" plugins)
if(bad)
  message(FATAL_ERROR "creepdem plugins --json printed invalid JSON (${bad}):\n${json}")
endif()
set(found "")
if(count GREATER 0)
  math(EXPR last "${count} - 1")
  foreach(k RANGE ${last})
    string(JSON name GET "${json}" plugins ${k} name)
    string(JSON file GET "${json}" plugins ${k} file)
    list(APPEND found ${name})
    if(name STREQUAL "example_hertz" AND NOT file STREQUAL lib)
      message(FATAL_ERROR "example_hertz was loaded from ${file}, expected ${lib}")
    endif()
  endforeach()
endif()
foreach(want example_hertz linear)
  if(NOT want IN_LIST found)
    message(FATAL_ERROR "creepdem plugins does not list '${want}' (it lists: ${found}):\n${json}")
  endif()
endforeach()
# Other plugins' problems are theirs; these two must load cleanly.
string(JSON problems LENGTH "${json}" problems)
if(problems GREATER 0)
  math(EXPR last "${problems} - 1")
  foreach(k RANGE ${last})
    string(JSON text GET "${json}" problems ${k})
    if(text MATCHES "example_hertz|libcreepdem_linear")
      message(FATAL_ERROR "creepdem plugins reports a problem: ${text}")
    endif()
    message(STATUS "(another plugin's problem: ${text})")
  endforeach()
endif()
message(STATUS "out-of-tree plugin built against ${prefix} and loaded: ${found}")
