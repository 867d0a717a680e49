creepdem_add_plugin(burgers_damage SOURCES damage.cpp)
