# sketch: what a drawing session is judged by — distances to the ground truth, topology, latency,
# the true-curves reconstruction (fires_sketch, namespace fires::sketch). `fires sketch` reports them.
add_library(fires_sketch STATIC src/measures.cpp)
target_include_directories(fires_sketch PUBLIC include)
target_link_libraries(fires_sketch PUBLIC fires_geometry fires_motion)

fires_doctest(test_sketch_measures SOURCES tests/test_measures.cpp LIBS fires_sketch TIMEOUT 120 LABELS sketch)
