# Boost.Test suites, one executable per file test_*.cpp, each registered with CTest.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# Tests load plugins at run time: building a test builds every plugin and the CLI first.
get_property(plugin_targets GLOBAL PROPERTY CREEPDEM_PLUGIN_TARGETS)
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE creepdem_core Boost::unit_test_framework creepdem_warnings)
  target_compile_definitions(${name} PRIVATE
    CREEPDEM_PLUGIN_DIR="${CREEPDEM_PLUGIN_OUTPUT_DIR}"
    CREEPDEM_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/test_plugins"
    CREEPDEM_FIXTURE_DIR="${CMAKE_CURRENT_BINARY_DIR}/stage_fixtures"
    CREEPDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CREEPDEM_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(${name} creepdem ${plugin_targets})
  if(name STREQUAL "test_study_pages")
    # One test per study but creep_validation (test_study_creep_validation runs it); paper.yaml is their list.
    foreach(study burgers_fit micro_parameters aggregate_positions stress_levels aggregate_homogeneity
                  mortar_homogeneity temperature)
      add_test(NAME study_${study} COMMAND ${name} -- ${study})
      set_tests_properties(study_${study} PROPERTIES TIMEOUT 900)
    endforeach()
  else()
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES TIMEOUT 600)
  endif()
endforeach()
add_subdirectory(stage_fixtures)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_plugins/CMakeLists.txt)
  add_subdirectory(test_plugins)
endif()

# A bounded libFuzzer run of the two reader harnesses (tests/fuzz). scripts/fuzz.sh builds them with clang in
# a tree of its own, replays tests/fuzz/regressions/ and fuzzes each harness for 20 s; any finding fails.
option(CREEPDEM_FUZZ_TEST "run the libFuzzer harnesses for a bounded time as a CTest test" ON)
if(CREEPDEM_FUZZ_TEST AND NOT CREEPDEM_FUZZ)
  add_test(NAME fuzz_readers COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh 20)
  set_tests_properties(fuzz_readers PROPERTIES ENVIRONMENT "BUILD_DIR=${CMAKE_BINARY_DIR}/fuzz-clang;JOBS=2"
                                               TIMEOUT 900)
endif()
# The fuzz build itself (clang, -DCREEPDEM_FUZZ=ON, made by scripts/fuzz.sh) adds the harness targets.
if(CREEPDEM_FUZZ)
  add_subdirectory(fuzz)
endif()
