creepdem_add_plugin(postprocess SOURCES postprocess.cpp)
