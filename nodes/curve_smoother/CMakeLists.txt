# Curve smoother (thesis §4.1.3): lib/ holds the Gaussian smoothing (final and causal preview),
# distance sampling, the constrained weighted B-spline fit and arc-length resampling, and the
# stroke bracketing (no ZeroMQ); the node maps PenPose + PenEvent → Stroke / SmoothedCurve.
add_library(fires_curve_smoother STATIC lib/gaussian.cpp lib/bspline.cpp lib/stroke.cpp)
target_include_directories(fires_curve_smoother PUBLIC lib)
target_link_libraries(fires_curve_smoother PUBLIC Eigen3::Eigen)

fires_doctest(test_curve_smoother_lib SOURCES tests/test_smoother.cpp LIBS fires_curve_smoother TIMEOUT 60 LABELS tracking)

add_executable(fires-curve-smoother curve_smoother_main.cpp)
target_link_libraries(fires-curve-smoother PRIVATE fires_runtime fires_graph_file fires_curve_smoother fires_tracking_msgs)
add_executable(fires-curve-recorder curve_recorder_main.cpp)
target_link_libraries(fires-curve-recorder PRIVATE fires_runtime fires_graph_file nlohmann_json::nlohmann_json)
