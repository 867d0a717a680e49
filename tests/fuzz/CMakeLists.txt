# libFuzzer harnesses for the readers of user files (configure with -DCREEPDEM_FUZZ=ON and clang;
# scripts/fuzz.sh configures, builds and runs them). Each harness compiles the reader's own sources with
# -fsanitize=fuzzer,address,undefined rather than linking creepdem_core, so the code under test is
# instrumented for coverage and sanitizers; the libraries it calls (yaml-cpp, fmt) are not.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CREEPDEM_FUZZ=ON needs clang for libFuzzer: configure with "
                      "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz.sh does)")
endif()

# -fno-sanitize-recover: an undefined-behaviour report stops the run, so libFuzzer saves the input.
set(CREEPDEM_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
set(core_src ${CMAKE_SOURCE_DIR}/core/src)
# Paths from this file's own folder, not the current directory's: scripts/fuzz.sh may include() this file at
# the end of the top-level configure when tests/CMakeLists.txt does not add the folder.
set(CREEPDEM_FUZZ_DIR ${CMAKE_CURRENT_LIST_DIR})

function(creepdem_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_executable(${name} ${CREEPDEM_FUZZ_DIR}/${name}.cpp ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/core/include)
  target_compile_options(${name} PRIVATE ${CREEPDEM_FUZZ_FLAGS} -Wall -Wextra -Wpedantic -Wno-unused-parameter)
  target_link_options(${name} PRIVATE ${CREEPDEM_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE fmt::fmt yaml-cpp ${CMAKE_DL_LIBS})
  # fuzz_targets.hpp serves every harness; only fuzz_pipeline loads plugins from these folders.
  target_compile_definitions(${name} PRIVATE
    CREEPDEM_FIXTURE_DIR="${CMAKE_BINARY_DIR}/tests/stage_fixtures"
    CREEPDEM_PLUGIN_DIR="${CREEPDEM_PLUGIN_OUTPUT_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/fuzz)
endfunction()

# (a) the pipeline reader, over the stage fixtures and the real plugins (built first: the harness loads them).
# pipeline.cpp reads the measured curves a discrepancy section names (curves.cpp).
creepdem_add_fuzzer(fuzz_pipeline SOURCES ${core_src}/pipeline.cpp ${core_src}/plugin_loader.cpp ${core_src}/units.cpp
                                  ${core_src}/curves.cpp ${core_src}/atomic_file.cpp)
get_property(fuzz_plugin_targets GLOBAL PROPERTY CREEPDEM_PLUGIN_TARGETS)
add_dependencies(fuzz_pipeline creepdem_fixture_source creepdem_fixture_sink ${fuzz_plugin_targets})

# (b) the curve-CSV reader; write_curves, for the round trip, writes through atomic_file.
creepdem_add_fuzzer(fuzz_curves SOURCES ${core_src}/curves.cpp ${core_src}/atomic_file.cpp)
