# triangulator (thesis §4.1.1): the stage fires_triangulator (Params, Triangulator::process over the
# matcher's candidate pairs; the three methods are fires::vision's triangulation) and the node.
add_library(fires_triangulator STATIC src/triangulator.cpp)
target_include_directories(fires_triangulator PUBLIC include)
target_link_libraries(fires_triangulator PUBLIC fires_vision)

fires_doctest(test_triangulator SOURCES tests/test_triangulator.cpp LIBS fires_triangulator TIMEOUT 60 LABELS tracking)

add_executable(fires-triangulator triangulator_main.cpp)
target_link_libraries(fires-triangulator PRIVATE fires_runtime fires_graph_file fires_triangulator)
