# iss_editor (thesis §5): the stage fires_iss_editor (Params, Editor over plain curves, commands and
# pen events; the tools are fires::geometry::iss) and the node fires-iss-editor.
add_library(fires_iss_editor STATIC src/editor.cpp)
target_include_directories(fires_iss_editor PUBLIC include)
target_link_libraries(fires_iss_editor PUBLIC fires_geometry fires_msgs)

fires_doctest(test_iss_editor SOURCES tests/test_iss_editor.cpp LIBS fires_iss_editor TIMEOUT 60)

add_executable(fires-iss-editor iss_editor_main.cpp)
target_link_libraries(fires-iss-editor PRIVATE fires_runtime fires_graph_file fires_mesh_codec fires_iss_editor)
