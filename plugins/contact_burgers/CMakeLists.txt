creepdem_add_plugin(burgers SOURCES burgers.cpp)
