# Unit tests of the geometry library (no processes started).
fires_doctest(test_geometry_mesh_io SOURCES test_mesh_io.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_geometry_operators SOURCES test_operators.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_geometry_smoothing SOURCES test_smoothing.cpp LIBS fires_geometry TIMEOUT 300)
fires_doctest(test_geometry_solvers SOURCES test_solvers.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_simplify_core SOURCES test_simplify_core.cpp LIBS fires_geometry TIMEOUT 120)
# Deformation (§2.3): linear models, nonlinear models, the drag API and its inputs.
fires_doctest(test_deform_linear SOURCES test_deform_linear.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_deform_nonlinear SOURCES test_deform_nonlinear.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_deform_api SOURCES test_deform_api.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_remesh_sizing SOURCES test_remesh_sizing.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_remesh_regularization SOURCES test_remesh_regularization.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_remesh_adaptive SOURCES test_remesh_adaptive.cpp LIBS fires_geometry TIMEOUT 300)
