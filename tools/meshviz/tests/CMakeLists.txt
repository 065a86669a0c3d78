# meshviz's App (panels, jobs, undo, Log) driven frame by frame under a real GL context (EGL).
fires_doctest(test_meshviz_app SOURCES test_meshviz_app.cpp LIBS meshviz_core TIMEOUT 300)
set_property(TEST test_meshviz_app APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
