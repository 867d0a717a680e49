# The engine library (everything but the command line) and the creepdem executable.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(creepdem_core STATIC ${CORE_SOURCES})
target_include_directories(creepdem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(creepdem_core
  PUBLIC Eigen3::Eigen fmt::fmt yaml-cpp OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES} ${CMAKE_DL_LIBS}
  PRIVATE creepdem_warnings)
target_include_directories(creepdem_core PUBLIC ${HDF5_C_INCLUDE_DIRS})

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(creepdem ${CLI_SOURCES})
target_link_libraries(creepdem PRIVATE creepdem_core CLI11::CLI11 creepdem_warnings)
install(TARGETS creepdem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The commit the binary is built from, for the provenance of every run: looked up at every build (not only at
# configure time, which left the commit of the first configure in every later run's summary).
set(CREEPDEM_COMMIT_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(CREEPDEM_COMMIT_HEADER ${CREEPDEM_COMMIT_DIR}/creepdem_git_commit.hpp)
set(CREEPDEM_COMMIT_COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${CREEPDEM_COMMIT_HEADER}
    -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake)
execute_process(COMMAND ${CREEPDEM_COMMIT_COMMAND})
add_custom_target(creepdem_git_commit COMMAND ${CREEPDEM_COMMIT_COMMAND} BYPRODUCTS ${CREEPDEM_COMMIT_HEADER} VERBATIM)
add_dependencies(creepdem_core creepdem_git_commit)
target_include_directories(creepdem_core PRIVATE ${CREEPDEM_COMMIT_DIR})

# MPI for sweeps over ranks (optional: without it every run is one rank).
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(creepdem_core PUBLIC nlohmann_json::nlohmann_json)
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  target_link_libraries(creepdem_core PUBLIC MPI::MPI_C)
  target_compile_definitions(creepdem_core PUBLIC CREEPDEM_WITH_MPI=1)
  message(STATUS "creepdem: MPI found, sweeps can run over ranks")
else()
  message(STATUS "creepdem: MPI not found, sweeps run on one rank")
endif()

# CHOLMOD (SuiteSparse) for the quasi-static solver's sparse factorisation: supernodal, several times faster
# than Eigen's simplicial LDL^T on a specimen's stiffness matrix. Optional: without it Eigen's is used.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
  target_include_directories(creepdem_core PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(creepdem_core PUBLIC ${CHOLMOD_LIBRARY})
  set_source_files_properties(src/quasi_static.cpp PROPERTIES COMPILE_DEFINITIONS "CREEPDEM_WITH_CHOLMOD=1")
  message(STATUS "creepdem: CHOLMOD found (${CHOLMOD_LIBRARY}), used by the quasi-static solver")
else()
  message(STATUS "creepdem: CHOLMOD not found, the quasi-static solver uses Eigen's SimplicialLDLT")
endif()
