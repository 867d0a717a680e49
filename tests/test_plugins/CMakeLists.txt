# Plugin libraries for test_plugin_loader, built by hand into this folder (CREEPDEM_TEST_PLUGIN_DIR):
# creepdem_add_plugin() would put them into the real plugin folder, where every run would trip over them.
#  - libcreepdem_bad_<defect>.so: one source (bad_plugin.c, plain C) with one defect each;
#  - libcreepdem_test_extra.so: a good plugin, found only through --plugin-path / CREEPDEM_PLUGIN_PATH.
# Also registers the out-of-tree SDK test (tests/out_of_tree.cmake).
set(bad_defects wrong_major missing_entry small_struct newer_minor null_compute)
set(test_plugin_targets "")
foreach(defect ${bad_defects})
  set(target test_plugin_bad_${defect})
  add_library(${target} MODULE bad_plugin.c)
  string(TOUPPER ${defect} DEFECT)
  target_compile_definitions(${target} PRIVATE BAD_${DEFECT} PLUGIN_NAME="bad_${defect}")
  list(APPEND test_plugin_targets ${target})
endforeach()
add_library(test_plugin_extra MODULE test_extra.cpp)
set_target_properties(test_plugin_extra PROPERTIES OUTPUT_NAME creepdem_test_extra)
list(APPEND test_plugin_targets test_plugin_extra)

foreach(target ${test_plugin_targets})
  target_link_libraries(${target} PRIVATE creepdem_plugin_sdk creepdem_warnings)
  if(NOT target STREQUAL test_plugin_extra)
    string(REPLACE "test_plugin_" "creepdem_" output ${target})
    set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output})
  endif()
  set_target_properties(${target} PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                        C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endforeach()
if(TARGET test_plugin_loader)
  # The loader tests open these libraries and run the CLI (which loads the real plugins).
  add_dependencies(test_plugin_loader ${test_plugin_targets} creepdem)
endif()

# The installed SDK builds examples/contact_plugin_out_of_tree, and the installed CLI loads the result.
# Its scratch folder is outside this one, so the loader tests never see the plugins it builds or installs.
add_test(NAME out_of_tree_plugin
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_BINARY_DIR}/out_of_tree_test -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/../out_of_tree.cmake)
set_tests_properties(out_of_tree_plugin PROPERTIES TIMEOUT 120)
