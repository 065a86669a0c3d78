# bench-render: meshviz's frame time against a bare draw of the same buffers, and picking
# (run.sh builds and runs it; not part of the default build).
add_executable(bench-render EXCLUDE_FROM_ALL bench_render.cpp)
target_link_libraries(bench-render PRIVATE meshviz_core CLI11::CLI11 nlohmann_json::nlohmann_json)
