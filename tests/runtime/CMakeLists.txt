# Runtime integration tests: the end of a stream under backpressure, with real processes started
# by the real launcher (the runtime's unit tests are in graph/runtime/tests).
add_executable(fires-test-slow-sink slow_sink_main.cpp)
target_link_libraries(fires-test-slow-sink PRIVATE fires_runtime fires_graph_file fires_demo)

fires_doctest(test_end_of_stream SOURCES test_end_of_stream.cpp LIBS fires_runtime fires_graph_file
              nlohmann_json::nlohmann_json TIMEOUT 120)
add_dependencies(test_end_of_stream fires fires-demo-counter fires-test-slow-sink)

fires_doctest(test_restart_rate SOURCES test_restart_rate.cpp LIBS fires_runtime fires_graph_file TIMEOUT 120)
add_dependencies(test_restart_rate fires fires-demo-counter fires-demo-relay fires-demo-sink)

fires_doctest(test_stop_budget SOURCES test_stop_budget.cpp LIBS fires_runtime fires_graph_file
              nlohmann_json::nlohmann_json TIMEOUT 120)
add_dependencies(test_stop_budget fires fires-demo-counter fires-demo-relay fires-demo-sink)
