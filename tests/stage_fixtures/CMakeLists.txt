# Tiny stage plugins used only by the pipeline-runner tests (kept out of the real plugin folder).
foreach(name fixture_source fixture_sink)
  creepdem_add_plugin(${name} SOURCES ${name}.cpp OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
