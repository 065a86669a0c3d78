# renderer (issue 16; thesis §3.2, Figs. 5.2, 7.2–7.10): the stage fires_renderer (Params, LiveView:
# keep-last state, bounded events, a throttled render thread on fires::render, headless PNGs) and the node.
add_library(fires_renderer STATIC src/live_view.cpp src/from_msgs.cpp)
target_include_directories(fires_renderer PUBLIC include)
target_link_libraries(fires_renderer PUBLIC fires_render fires_msgs Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)

fires_doctest(test_renderer SOURCES tests/test_live_view.cpp LIBS fires_renderer nlohmann_json::nlohmann_json TIMEOUT 120)
set_property(TEST test_renderer APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")

add_executable(fires-renderer renderer_main.cpp)
target_link_libraries(fires-renderer PRIVATE fires_runtime fires_graph_file fires_renderer)
