# Geometry core: IO/validation, operators, solvers, smoothing, meshproc CLI.
fires_doctest(test_geometry_mesh_io SOURCES test_mesh_io.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_geometry_operators SOURCES test_operators.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_geometry_smoothing SOURCES test_smoothing.cpp LIBS fires_geometry TIMEOUT 300)
fires_doctest(test_geometry_solvers SOURCES test_solvers.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_geometry_meshproc_cli SOURCES test_meshproc_cli.cpp LIBS fires_geometry TIMEOUT 300)
add_dependencies(test_geometry_meshproc_cli meshproc)
