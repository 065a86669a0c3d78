# fires_geometry: mesh processing and reconstruction (no ZeroMQ, no windows).
# Sources are discovered so independent algorithms can be added without editing this file.
file(GLOB_RECURSE geometry_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(geometry_sources)
  add_library(fires_geometry STATIC ${geometry_sources})
  target_include_directories(fires_geometry PUBLIC include)
  target_link_libraries(fires_geometry PUBLIC OpenMeshCore OpenMeshTools Eigen3::Eigen)
  # ISS session files are JSON.
  target_link_libraries(fires_geometry PRIVATE nlohmann_json::nlohmann_json)
  # SuiteSparse CHOLMOD (Debian libsuitesparse-dev ships no CMake package): optional, used by
  # the sparse Cholesky solver when present (solvers.hpp: cholmod_available()).
  find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(CHOLMOD_LIBRARY cholmod)
  if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
    target_include_directories(fires_geometry PRIVATE ${CHOLMOD_INCLUDE_DIR})
    target_link_libraries(fires_geometry PRIVATE ${CHOLMOD_LIBRARY})
    target_compile_definitions(fires_geometry PRIVATE FIRES_HAVE_CHOLMOD=1)
    message(STATUS "fires_geometry: CHOLMOD found (${CHOLMOD_LIBRARY})")
  else()
    message(STATUS "fires_geometry: CHOLMOD not found, sparse Cholesky uses Eigen SimplicialLDLT")
  endif()
  # OpenSubdiv 3.5 (Debian libosd-dev) for Catmull-Clark with creases: its CMake package names a
  # static libosdCPU.a that Debian does not ship, so find_package(OpenSubdiv) fails; link the
  # shared library directly. Required: the reconstruction's subdivision needs it.
  find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/far/topologyRefiner.h REQUIRED)
  find_library(OPENSUBDIV_CPU_LIBRARY osdCPU REQUIRED)
  target_include_directories(fires_geometry SYSTEM PRIVATE ${OPENSUBDIV_INCLUDE_DIR})
  target_link_libraries(fires_geometry PRIVATE ${OPENSUBDIV_CPU_LIBRARY})
else()
  add_library(fires_geometry INTERFACE)
  target_include_directories(fires_geometry INTERFACE include)
  target_link_libraries(fires_geometry INTERFACE OpenMeshCore OpenMeshTools Eigen3::Eigen)
endif()
add_subdirectory(tests)
