creepdem_add_plugin(loading SOURCES loading.cpp)
