add_executable(bench-runtime bench_runtime.cpp)
target_link_libraries(bench-runtime PRIVATE fires_graph nlohmann_json::nlohmann_json)
