# A node publishing PenPose, so fixtures can wire mismatching types.
add_executable(fires-test-pose-source pose_source_main.cpp)
target_link_libraries(fires-test-pose-source PRIVATE fires_runtime fires_graph_file fires_launch)

fires_doctest(test_graph_validate SOURCES test_validate.cpp LIBS fires_runtime fires_graph_file fires_launch)
add_dependencies(test_graph_validate fires fires-test-pose-source fires-demo-counter fires-demo-relay fires-demo-sink)
fires_doctest(test_graph_runtime SOURCES test_runtime.cpp LIBS fires_runtime fires_graph_file fires_launch)
