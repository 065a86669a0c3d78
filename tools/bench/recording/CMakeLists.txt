# Recording benchmark (tools/bench/recording/record_throughput.sh): a cheap camera stand-in
# and a storage-only writer benchmark; the script runs them next to dd.
add_executable(fires-bench-frame-source frame_source_main.cpp)
target_link_libraries(fires-bench-frame-source PRIVATE fires_runtime fires_graph_file fires_recording)
add_executable(fires-bench-recording record_storage_bench.cpp)
target_link_libraries(fires-bench-recording PRIVATE fires_runtime fires_graph_file fires_recording)
