# Multilevel simplification (thesis §2.4, App. A): library unit tests and the CLIs as processes.
fires_doctest(test_simplify_core SOURCES test_simplify_core.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_simplify_cli SOURCES test_simplify_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_simplify_cli simplify simplify-check)
# The test and the tools it starts inherit this (effective only in the sanitizer build).
set_property(TEST test_simplify_cli APPEND PROPERTY ENVIRONMENT
  "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-openmesh.supp:print_suppressions=0")
