# Reproducible experiments (thesis tables and figures): each subfolder with a CMakeLists.txt.
if(NOT FIRES_BUILD_BENCHMARKS)
  return()  # the sanitizer build skips them (tools/setup.sh --sanitize): no test runs them
endif()
fires_add_subdirectories(tools/experiments)
