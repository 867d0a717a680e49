creepdem_add_plugin(air_voids SOURCES air_voids.cpp)
