# Triangulator (thesis §4.1.1): lib/ holds the stereo geometry and the three triangulation
# methods (no ZeroMQ); the node wires it to StereoMatches → LedPoints3D.
add_library(fires_triangulator STATIC lib/stereo_geometry.cpp lib/triangulate.cpp)
target_include_directories(fires_triangulator PUBLIC lib)
target_link_libraries(fires_triangulator PUBLIC Eigen3::Eigen)

fires_doctest(test_triangulator_lib SOURCES tests/test_triangulate.cpp LIBS fires_triangulator TIMEOUT 60 LABELS tracking)
