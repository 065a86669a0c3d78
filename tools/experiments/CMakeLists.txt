# Reproducible experiments (thesis tables and figures): each subfolder with a CMakeLists.txt.
fires_add_subdirectories(tools/experiments)
