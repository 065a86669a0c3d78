# fires_geometry: mesh processing and reconstruction (no ZeroMQ, no windows).
# Sources are discovered so independent algorithms can be added without editing this file.
file(GLOB_RECURSE geometry_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(geometry_sources)
  add_library(fires_geometry STATIC ${geometry_sources})
  target_include_directories(fires_geometry PUBLIC include)
  target_link_libraries(fires_geometry PUBLIC OpenMeshCore OpenMeshTools Eigen3::Eigen)
else()
  add_library(fires_geometry INTERFACE)
  target_include_directories(fires_geometry INTERFACE include)
  target_link_libraries(fires_geometry INTERFACE OpenMeshCore OpenMeshTools Eigen3::Eigen)
endif()
