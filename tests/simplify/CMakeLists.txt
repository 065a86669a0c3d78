# Multilevel simplification (thesis §2.4, App. A): library unit tests and the CLIs as processes.
fires_doctest(test_simplify_core SOURCES test_simplify_core.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_simplify_cli SOURCES test_simplify_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_simplify_cli simplify simplify-check)
