# A node publishing PenPose, so fixtures can wire mismatching types.
add_executable(fires-test-pose-source pose_source_main.cpp)
target_link_libraries(fires-test-pose-source PRIVATE fires_runtime fires_graph_file)

# `fires validate` and `fires launch` on the fixtures and the shipped graphs.
fires_doctest(test_graph_validate SOURCES test_validate.cpp LIBS fires_graph_file)
add_dependencies(test_graph_validate fires fires-test-pose-source fires-demo-counter fires-demo-relay fires-demo-sink)
