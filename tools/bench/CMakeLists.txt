# Benchmarks (not tests): run the scripts here; they measure a peer in the same run.
add_executable(fires-bench-frame-source frame_source_main.cpp)
target_link_libraries(fires-bench-frame-source PRIVATE fires_graph)
add_executable(fires-bench-recording record_storage_bench.cpp)
target_link_libraries(fires-bench-recording PRIVATE fires_graph)
