# chaos-soak: the live tracking graph under seeded SIGKILL/SIGSTOP faults (fires/chaos/chaos.hpp).
add_library(fires_chaos STATIC src/chaos.cpp)
target_include_directories(fires_chaos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
fires_doctest(test_chaos SOURCES tests/test_chaos.cpp LIBS fires_chaos TIMEOUT 30)

add_executable(chaos-soak chaos_soak_main.cpp)
target_compile_definitions(chaos-soak PRIVATE FIRES_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(chaos-soak PRIVATE fires_chaos fires_runtime fires_launch fires_args nlohmann_json::nlohmann_json)
