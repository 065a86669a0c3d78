# Triangulator (thesis §4.1.1): lib/ holds the stereo geometry and the three triangulation
# methods (no ZeroMQ); the node wires it to StereoMatches → LedPoints3D.
add_library(fires_triangulator STATIC lib/stereo_geometry.cpp lib/triangulate.cpp)
target_include_directories(fires_triangulator PUBLIC lib)
target_link_libraries(fires_triangulator PUBLIC Eigen3::Eigen)

# The geometry from calibration / rig files (the vision side's loaders); used by the nodes and
# the experiments, not by the algorithms.
add_library(fires_tracking_calibration STATIC lib/calibration_io.cpp)
target_link_libraries(fires_tracking_calibration PUBLIC fires_triangulator fires_vision_model)

# Message ↔ Eigen conversions for the tracking nodes' wiring (header only).
add_library(fires_tracking_msgs INTERFACE)
target_include_directories(fires_tracking_msgs INTERFACE msg)
target_link_libraries(fires_tracking_msgs INTERFACE fires_msgs Eigen3::Eigen)

fires_doctest(test_triangulator_lib SOURCES tests/test_triangulate.cpp LIBS fires_triangulator TIMEOUT 60 LABELS tracking)

add_executable(fires-triangulator triangulator_main.cpp)
target_link_libraries(fires-triangulator PRIVATE fires_runtime fires_graph_file fires_triangulator fires_tracking_calibration fires_tracking_msgs)
