creepdem_add_plugin(gradation SOURCES gradation.cpp)
