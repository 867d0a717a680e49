creepdem_add_plugin(clumps SOURCES clumps.cpp)
