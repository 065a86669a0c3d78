# The mesh command-line tools run as processes: meshproc and simplify (App. A).
fires_doctest(test_geometry_meshproc_cli SOURCES test_meshproc_cli.cpp LIBS fires_geometry TIMEOUT 300)
add_dependencies(test_geometry_meshproc_cli meshproc)
fires_doctest(test_simplify_cli SOURCES test_simplify_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_simplify_cli simplify simplify-check)
fires_doctest(test_deform_cli SOURCES test_deform_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_deform_cli meshproc)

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
if(FIRES_SANITIZE)
  # Under GLX, Mesa's driver allocations are reported with one unsymbolised frame (the driver is
  # dlclose'd at exit, and its frames carry no frame pointers), so no suppression can match them:
  # the window test runs without leak detection. meshviz's own code is leak-checked headless (EGL)
  # by test_meshviz_cli and test_meshviz_app; ASan's other checks and UBSan stay on here.
  set_property(TEST test_meshviz_window APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
fires_doctest(test_remesh_cli SOURCES test_remesh_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_remesh_cli meshproc)
fires_doctest(test_reconstruct_cli SOURCES test_reconstruct_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 600)
add_dependencies(test_reconstruct_cli fires-reconstruct)
# fires-iss: scripted sketching sessions and session files (issue 14).
fires_doctest(test_iss_cli SOURCES test_iss_cli.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 120)
add_dependencies(test_iss_cli fires-iss)
