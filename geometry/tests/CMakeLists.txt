# Unit tests of the geometry library (no processes started).
# Surface reconstruction (issue 15): subdivision, V1, V2, the validation table.
fires_doctest(test_recon_subdivision SOURCES test_recon_subdivision.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_recon_v2 SOURCES test_recon_v2.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_recon_pipeline SOURCES test_recon_pipeline.cpp LIBS fires_geometry TIMEOUT 300)
fires_doctest(test_recon_validation SOURCES test_recon_validation.cpp LIBS fires_geometry TIMEOUT 600)
fires_doctest(test_geometry_mesh_io SOURCES test_mesh_io.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_geometry_operators SOURCES test_operators.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_geometry_smoothing SOURCES test_smoothing.cpp LIBS fires_geometry TIMEOUT 300)
fires_doctest(test_geometry_solvers SOURCES test_solvers.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_simplify_core SOURCES test_simplify_core.cpp LIBS fires_geometry TIMEOUT 120)
fires_doctest(test_iss_polyline_mesh SOURCES test_iss_polyline_mesh.cpp LIBS fires_geometry TIMEOUT 60)
fires_doctest(test_iss_insert SOURCES test_iss_insert.cpp LIBS fires_geometry TIMEOUT 60)
fires_doctest(test_iss_tools SOURCES test_iss_tools.cpp LIBS fires_geometry TIMEOUT 120)
