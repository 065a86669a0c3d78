# The mesh command-line tools run as processes: meshproc and simplify (App. A).
fires_doctest(test_geometry_meshproc_cli SOURCES test_meshproc_cli.cpp LIBS fires_geometry TIMEOUT 300)
add_dependencies(test_geometry_meshproc_cli meshproc)
fires_doctest(test_simplify_cli SOURCES test_simplify_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_simplify_cli simplify simplify-check)

# meshviz headless (EGL: no display needed): snapshots judged by their pixels, picks against the library.
fires_doctest(test_meshviz_cli SOURCES test_meshviz_cli.cpp LIBS fires_geometry fires_render nlohmann_json::nlohmann_json
              TIMEOUT 600)
add_dependencies(test_meshviz_cli meshviz)
set_property(TEST test_meshviz_cli APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
# meshviz's window on its own Xvfb (started by the test).
fires_doctest(test_meshviz_window SOURCES test_meshviz_window.cpp LIBS fires_geometry TIMEOUT 180)
add_dependencies(test_meshviz_window meshviz)
set_property(TEST test_meshviz_window APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
# fires-iss: scripted sketching sessions and session files (issue 14).
fires_doctest(test_iss_cli SOURCES test_iss_cli.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 120)
add_dependencies(test_iss_cli fires-iss)
