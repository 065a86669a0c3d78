# Benchmarks: each subfolder with a CMakeLists.txt. They compare against a peer in the same run.
if(NOT FIRES_BUILD_BENCHMARKS)
  return()  # the sanitizer build skips them (tools/setup.sh --sanitize): no test runs them
endif()
fires_add_subdirectories(tools/bench)
