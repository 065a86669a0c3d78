# fires-reconstruct: the surface of a sketching session or of a network OBJ (thesis §6, issue 15).
add_executable(fires-reconstruct main.cpp)
target_link_libraries(fires-reconstruct PRIVATE fires_geometry CLI11::CLI11 nlohmann_json::nlohmann_json)
