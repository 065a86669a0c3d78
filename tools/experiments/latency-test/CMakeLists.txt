add_executable(latency-test latency_test.cpp)
target_compile_definitions(latency-test PRIVATE FIRES_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(latency-test PRIVATE fires_runtime fires_launch fires_args nlohmann_json::nlohmann_json)
# Built with the experiments only (FIRES_BUILD_BENCHMARKS): the graph's executables plus the tool.
fires_doctest(test_latency_test SOURCES tests/test_latency_test.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 150
              LABELS tracking)
add_dependencies(test_latency_test latency-test fires fires-pen-sim fires-pen-driver fires-camera-capture
                 fires-blob-detector fires-stereo-matcher fires-triangulator fires-led-identifier fires-kalman-fuser
                 fires-curve-smoother fires-curve-recorder)
