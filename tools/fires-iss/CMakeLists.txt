# fires-iss: scripted interactive-surface-sketching sessions (thesis §5) and session info.
add_executable(fires-iss main.cpp script.cpp)
target_link_libraries(fires-iss PRIVATE fires_geometry yaml-cpp CLI11::CLI11 nlohmann_json::nlohmann_json)
