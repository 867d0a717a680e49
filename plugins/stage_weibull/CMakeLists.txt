creepdem_add_plugin(weibull SOURCES weibull.cpp)
