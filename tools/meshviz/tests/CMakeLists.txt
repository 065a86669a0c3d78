# meshviz's App (panels, jobs, undo, Log) driven frame by frame under a real GL context (EGL).
fires_doctest(test_meshviz_app SOURCES test_meshviz_app.cpp LIBS meshviz_core TIMEOUT 300)
set_property(TEST test_meshviz_app APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
# The Deformation panel driven by scripted keys and mouse strokes (paint F and H, drag the handle).
fires_doctest(test_meshviz_deformation SOURCES test_meshviz_deformation.cpp LIBS meshviz_core TIMEOUT 300)
set_property(TEST test_meshviz_deformation APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
# The Remeshing panel: runs with progress, the asked size, Undo, Cancel at a pass boundary.
fires_doctest(test_meshviz_remeshing SOURCES test_meshviz_remeshing.cpp LIBS meshviz_core TIMEOUT 300)
set_property(TEST test_meshviz_remeshing APPEND PROPERTY ENVIRONMENT
             "LSAN_OPTIONS=suppressions=${FIRES_RENDER_LSAN_SUPPRESSIONS}:print_suppressions=0")
