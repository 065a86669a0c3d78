# The renderer node in real graphs: a recorded tracking run replayed by `fires replay` through the
# real curve smoother into the renderer (headless, EGL, throttled).
set(renderer_graph_bins fires fires-pen-sim fires-pen-driver fires-camera-capture fires-blob-detector
    fires-stereo-matcher fires-triangulator fires-led-identifier fires-kalman-fuser fires-curve-smoother
    fires-curve-recorder fires-renderer)
fires_doctest(test_renderer_graph SOURCES test_renderer_graph.cpp LIBS fires_render nlohmann_json::nlohmann_json
              TIMEOUT 240 LABELS tracking)
add_dependencies(test_renderer_graph ${renderer_graph_bins})
set_property(TEST test_renderer_graph APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")

# The renderer's command panel driving the real ISS editor: a curve source, the editor and the renderer
# (scripted clicks on its own panel) under `fires launch`, the Commands and the editor's answers recorded.
add_executable(fires-test-curve-source curve_source_main.cpp)
target_link_libraries(fires-test-curve-source PRIVATE fires_runtime fires_graph_file)
fires_doctest(test_renderer_editor SOURCES test_renderer_editor.cpp LIBS fires_recording fires_msgs Eigen3::Eigen
              nlohmann_json::nlohmann_json TIMEOUT 180)
add_dependencies(test_renderer_editor fires fires-test-curve-source fires-iss-editor fires-renderer)
set_property(TEST test_renderer_editor APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
