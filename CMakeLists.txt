cmake_minimum_required(VERSION 3.22)
project(creepdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(CREEPDEM_NATIVE "Tune for this machine's CPU (-march=native)" OFF)

# Layout of the build tree: the CLI in bin/, plugins in plugins/ (found from the executable's location).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CREEPDEM_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/plugins)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Boost REQUIRED COMPONENTS unit_test_framework)

add_library(creepdem_warnings INTERFACE)
# -Wno-restrict: GCC 12 reports a false positive inside std::string at -O3 (GCC bug 105329).
target_compile_options(creepdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local -Wno-unused-parameter -Wno-restrict)
if(CREEPDEM_NATIVE)
  # -ffp-contract=off: with FMA available GCC fuses a * b + c wherever it likes, and one expression inlined in two
  # places can then round differently in each, which breaks what the engine promises to the bit (a restored
  # checkpoint or cached specimen continuing as the run that wrote it, advance(n) as n steps). The default
  # build's kernel clones (core/src/forces.cpp) keep their fused instructions: one expression, one clone.
  target_compile_options(creepdem_warnings INTERFACE -march=native -ffp-contract=off)
endif()

# Header-only plugin SDK: the C ABI and the C++ helper. Plugins need nothing else.
add_library(creepdem_plugin_sdk INTERFACE)
target_include_directories(creepdem_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/core/include> $<INSTALL_INTERFACE:include>)

include(cmake/CreepdemPlugin.cmake)

enable_testing()
add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(tests)
add_subdirectory(bench)
add_subdirectory(reports)

# Install: CLI, plugins, the plugin SDK headers and a CMake package for out-of-tree plugins.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(FILES core/include/creepdem/plugin_abi.h core/include/creepdem/plugin_helper.hpp
              core/include/creepdem/stage_abi.h core/include/creepdem/stage_helper.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/creepdem)
install(TARGETS creepdem_plugin_sdk EXPORT creepdemTargets)
install(EXPORT creepdemTargets NAMESPACE creepdem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/creepdem)
configure_package_config_file(cmake/creepdemConfig.cmake.in ${CMAKE_BINARY_DIR}/creepdemConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/creepdem)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/creepdemConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/creepdemConfig.cmake ${CMAKE_BINARY_DIR}/creepdemConfigVersion.cmake
              cmake/CreepdemPlugin.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/creepdem)
