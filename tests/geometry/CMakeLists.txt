# Geometry core: IO/validation, operators, solvers, smoothing, meshproc CLI.
fires_doctest(test_geometry_mesh_io SOURCES test_mesh_io.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_geometry_operators SOURCES test_operators.cpp LIBS fires_geometry TIMEOUT 120)
