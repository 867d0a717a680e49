creepdem_add_plugin(mortar_fill SOURCES mortar_fill.cpp)
