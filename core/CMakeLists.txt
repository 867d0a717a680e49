# The engine library (everything but the command line) and the creepdem executable.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(creepdem_core STATIC ${CORE_SOURCES})
target_include_directories(creepdem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(creepdem_core
  PUBLIC Eigen3::Eigen fmt::fmt yaml-cpp OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES} ${CMAKE_DL_LIBS}
  PRIVATE creepdem_warnings)
target_include_directories(creepdem_core PUBLIC ${HDF5_C_INCLUDE_DIRS})
# The force loop's square roots and divisions may neither set errno nor be assumed to trap (nothing reads either;
# the values are the same): otherwise GCC keeps each one scalar behind a branch and cannot vectorise the loops
# that take them.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/forces.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")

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

# An optional library that one source file uses: when its header and library are found (and `extra`, a
# further condition, holds), it is linked and `source` is compiled with `define`=1; the message says which.
function(creepdem_optional_library name header header_suffix library source define used_for fallback extra)
  find_path(${name}_INCLUDE_DIR ${header} PATH_SUFFIXES ${header_suffix})
  find_library(${name}_LIBRARY ${library})
  if(${name}_INCLUDE_DIR AND ${name}_LIBRARY AND ${extra})
    target_include_directories(creepdem_core PRIVATE ${${name}_INCLUDE_DIR})
    target_link_libraries(creepdem_core PUBLIC ${${name}_LIBRARY})
    set_source_files_properties(${source} PROPERTIES COMPILE_DEFINITIONS "${define}=1")
    message(STATUS "creepdem: ${name} found (${${name}_LIBRARY}), ${used_for}")
  else()
    message(STATUS "creepdem: ${name} not found, ${fallback}")
  endif()
endfunction()

# CHOLMOD (SuiteSparse) for the quasi-static solver's sparse factorisation: supernodal, several times faster
# than Eigen's simplicial LDL^T on a specimen's stiffness matrix. Optional: without it Eigen's is used.
creepdem_optional_library(CHOLMOD cholmod.h suitesparse cholmod src/quasi_static.cpp CREEPDEM_WITH_CHOLMOD
  "used by the quasi-static solver" "the quasi-static solver uses Eigen's SimplicialLDLT" TRUE)

# hypre's BoomerAMG, the multigrid preconditioner of the quasi-static solver on large specimens (from
# QuasiStaticOptions::multigrid_min_dofs unknowns). Optional: without it (or without MPI, which hypre needs)
# large specimens are factorised like small ones.
creepdem_optional_library(hypre HYPRE.h hypre HYPRE src/amg_preconditioner.cpp CREEPDEM_WITH_HYPRE
  "multigrid for large quasi-static solves" "large quasi-static solves are factorised too" MPI_C_FOUND)
