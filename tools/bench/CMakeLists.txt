# Benchmarks: each subfolder with a CMakeLists.txt. They compare against a peer in the same run.
fires_add_subdirectories(tools/bench)
