creepdem_add_plugin(burgers_fit SOURCES burgers_fit.cpp)
