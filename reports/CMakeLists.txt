# The report generator: reads a run folder (single run, sweep or pipeline of pipelines) and writes
# <run>/report/ (HTML pages, gnuplot figures). Linked into the creepdem CLI (`creepdem report RUN_DIR`).
find_package(nlohmann_json 3 REQUIRED)

# The CSS and HTML skeleton are compiled in, so an installed binary needs no template files at run time.
set(CREEPDEM_REPORT_TEMPLATES ${CMAKE_CURRENT_SOURCE_DIR}/templates/style.css ${CMAKE_CURRENT_SOURCE_DIR}/templates/page.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CREEPDEM_REPORT_TEMPLATES})
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/templates/style.css CREEPDEM_REPORT_CSS)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/templates/page.html CREEPDEM_REPORT_PAGE)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/templates.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/templates.cpp @ONLY)

file(GLOB REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(creepdem_report STATIC ${REPORT_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/templates.cpp)
target_include_directories(creepdem_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(creepdem_report PUBLIC creepdem_core PRIVATE nlohmann_json::nlohmann_json creepdem_warnings)

# The CLI (core/cli/cmd_report.cpp) and the test suite (tests/test_report.cpp) need the library. Those targets
# are defined in other folders (before this one); linking them from here keeps the report code in one place.
if(TARGET creepdem)
  target_link_libraries(creepdem PRIVATE creepdem_report)
endif()
if(TARGET test_report)
  target_link_libraries(test_report PRIVATE creepdem_report)
endif()
