creepdem_add_plugin(micro_parameters SOURCES micro_parameters.cpp)
# csv_io.hpp is shared with the burgers_fit stage (same author, no engine types).
target_include_directories(creepdem_micro_parameters PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../stage_burgers_fit)
