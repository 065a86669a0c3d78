# Curve insertion latency (CPU and wall) on grid networks of 10, 100 and 1,000 faces (run.sh prints the table).
add_executable(fires-bench-iss iss_bench.cpp)
target_link_libraries(fires-bench-iss PRIVATE fires_geometry fires_args nlohmann_json::nlohmann_json)
