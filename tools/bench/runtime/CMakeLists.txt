add_executable(bench-runtime bench_runtime.cpp)
target_link_libraries(bench-runtime PRIVATE fires_runtime fires_graph_file fires_launch nlohmann_json::nlohmann_json)
