# The mesh command-line tools run as processes: meshproc and simplify (App. A).
fires_doctest(test_geometry_meshproc_cli SOURCES test_meshproc_cli.cpp LIBS fires_geometry TIMEOUT 300)
add_dependencies(test_geometry_meshproc_cli meshproc)
fires_doctest(test_simplify_cli SOURCES test_simplify_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_simplify_cli simplify simplify-check)
fires_doctest(test_deform_cli SOURCES test_deform_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_deform_cli meshproc)
