# An out-of-tree creepdem contact plugin: needs only an installed creepdem (its plugin SDK package).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<creepdem prefix>
#   cmake --build build
#   <creepdem prefix>/bin/creepdem --plugin-path build plugins
cmake_minimum_required(VERSION 3.22)
project(creepdem_example_hertz VERSION 1.0.0 LANGUAGES CXX)

find_package(creepdem 0.1 REQUIRED)

# Builds libcreepdem_example_hertz.so into this build folder; `cmake --install` puts it into
# <CMAKE_INSTALL_PREFIX>/lib/creepdem/plugins (use the creepdem prefix to have creepdem find it by itself).
creepdem_add_plugin(example_hertz SOURCES example_hertz.cpp)

message(STATUS "creepdem command line: ${creepdem_EXECUTABLE}")
