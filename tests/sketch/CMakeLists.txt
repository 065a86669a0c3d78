# The iss_editor in a real graph: a scripted stroke player process and the editor process.
add_executable(fires-test-stroke-player stroke_player_main.cpp)
target_link_libraries(fires-test-stroke-player PRIVATE fires_runtime fires_graph_file nlohmann_json::nlohmann_json)

fires_doctest(test_sketch_editor SOURCES test_sketch_editor.cpp LIBS fires_runtime fires_launch TIMEOUT 60)
add_dependencies(test_sketch_editor fires fires-iss-editor fires-test-stroke-player)
