# Unit tests of the rendering library. The GL tests make their own EGL context (no display).
set(render_test_env "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
fires_doctest(test_render_math SOURCES test_color_map.cpp test_camera.cpp test_pen_navigation.cpp test_view_json.cpp
              LIBS fires_render TIMEOUT 60)
fires_doctest(test_render_scene SOURCES test_picking.cpp test_live_scene.cpp LIBS fires_render TIMEOUT 120)
fires_doctest(test_render_gl SOURCES test_render_gl.cpp LIBS fires_render TIMEOUT 120)
set_property(TEST test_render_gl APPEND PROPERTY ENVIRONMENT ${render_test_env})
