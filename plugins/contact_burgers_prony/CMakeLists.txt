creepdem_add_plugin(burgers_prony SOURCES prony.cpp)
