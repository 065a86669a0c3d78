add_executable(latency-test latency_test.cpp)
target_compile_definitions(latency-test PRIVATE FIRES_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(latency-test PRIVATE fires_runtime fires_launch fires_args nlohmann_json::nlohmann_json)
