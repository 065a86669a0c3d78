# curve_smoother (thesis §4.1.3): the stage fires_curve_smoother (Gaussian smoothing, final and
# causal preview, distance sampling, the constrained weighted B-spline fit, arc-length resampling,
# stroke bracketing) and the nodes fires-curve-smoother (PenPose + PenEvent → Stroke /
# SmoothedCurve) and fires-curve-recorder.
add_library(fires_curve_smoother STATIC src/gaussian.cpp src/bspline.cpp src/stroke.cpp src/curve_smoother.cpp)
target_include_directories(fires_curve_smoother PUBLIC include)
target_link_libraries(fires_curve_smoother PUBLIC Eigen3::Eigen)

fires_doctest(test_curve_smoother SOURCES tests/test_smoother.cpp tests/test_curve_smoother.cpp LIBS fires_curve_smoother TIMEOUT 60 LABELS tracking)

add_executable(fires-curve-smoother curve_smoother_main.cpp)
target_link_libraries(fires-curve-smoother PRIVATE fires_runtime fires_graph_file fires_curve_smoother)
add_executable(fires-curve-recorder curve_recorder_main.cpp)
target_link_libraries(fires-curve-recorder PRIVATE fires_runtime fires_graph_file nlohmann_json::nlohmann_json)
