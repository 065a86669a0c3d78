# fires_mesh_codec: lossless conversion between geometry's PolylineMesh and the PolylineMesh
# message (geometry/ itself never depends on the messages).
add_library(fires_mesh_codec STATIC src/polyline_mesh_codec.cpp)
target_include_directories(fires_mesh_codec PUBLIC include)
target_link_libraries(fires_mesh_codec PUBLIC fires_msgs fires_geometry)
fires_doctest(test_mesh_codec SOURCES tests/test_mesh_codec.cpp LIBS fires_mesh_codec TIMEOUT 60)
