# Pen integration tests: the real simulator, the real driver node, a real pty.
add_library(fires_pen_test_harness STATIC pen_harness.cpp)
target_link_libraries(fires_pen_test_harness PUBLIC fires_test_main fires_graph nlohmann_json::nlohmann_json)

fires_doctest(test_pen_link SOURCES test_pen_link.cpp LIBS fires_pen_test_harness fires_pen_driver TIMEOUT 120 LABELS pen)
add_dependencies(test_pen_link fires-pen-sim fires-pen-driver)
