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
add_executable(fires-test-scene-source scene_source_main.cpp)
target_link_libraries(fires-test-scene-source PRIVATE fires_runtime fires_graph_file fires_geometry)
fires_doctest(test_renderer_editor SOURCES test_renderer_editor.cpp LIBS fires_recording fires_msgs Eigen3::Eigen
              nlohmann_json::nlohmann_json TIMEOUT 180)
add_dependencies(test_renderer_editor fires fires-test-scene-source fires-iss-editor fires-renderer)
set_property(TEST test_renderer_editor APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")

# The renderer's window on an Xvfb the test starts: opens, shows the scene, closes on end-of-stream/SIGINT.
fires_doctest(test_renderer_window SOURCES test_renderer_window.cpp LIBS fires_render nlohmann_json::nlohmann_json
              TIMEOUT 180)
add_dependencies(test_renderer_window fires fires-test-scene-source fires-renderer)
set_property(TEST test_renderer_window APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
if(FIRES_SANITIZE)
  # GLX driver allocations cannot be suppressed (see tests/cli/CMakeLists.txt, test_meshviz_window); the
  # renderer's own code stays leak-checked headless by test_renderer and test_renderer_graph.
  set_property(TEST test_renderer_window APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
