# simplify: the App. A command line of the multilevel mesh simplification (thesis §2.4).
add_executable(simplify main.cpp)
target_link_libraries(simplify PRIVATE fires_geometry fires_args nlohmann_json::nlohmann_json)
# simplify-check: error measures and output-quality checks of a simplified mesh.
add_executable(simplify-check check_main.cpp)
target_link_libraries(simplify-check PRIVATE fires_geometry nlohmann_json::nlohmann_json)
