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
else()
  add_library(fires_geometry INTERFACE)
  target_include_directories(fires_geometry INTERFACE include)
  target_link_libraries(fires_geometry INTERFACE OpenMeshCore OpenMeshTools Eigen3::Eigen)
endif()
add_subdirectory(tests)
