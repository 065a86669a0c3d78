# The mesh command-line tools run as processes: meshproc and simplify (App. A).
fires_doctest(test_geometry_meshproc_cli SOURCES test_meshproc_cli.cpp LIBS fires_geometry TIMEOUT 300)
add_dependencies(test_geometry_meshproc_cli meshproc)
fires_doctest(test_simplify_cli SOURCES test_simplify_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_simplify_cli simplify simplify-check)
fires_doctest(test_remesh_cli SOURCES test_remesh_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(test_remesh_cli meshproc)
fires_doctest(test_reconstruct_cli SOURCES test_reconstruct_cli.cpp LIBS fires_geometry nlohmann_json::nlohmann_json TIMEOUT 600)
add_dependencies(test_reconstruct_cli fires-reconstruct)
# fires-iss: scripted sketching sessions and session files (issue 14).
fires_doctest(test_iss_cli SOURCES test_iss_cli.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 120)
add_dependencies(test_iss_cli fires-iss)
