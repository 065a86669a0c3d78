# bench-reconstruction: PolylineMesh → surface (V1, V2) for networks of 10 … 1,000 faces, and the
# subdivision alone beside OpenSubdiv's own refinement of the same cage, in the same run.
add_executable(bench-reconstruction bench_reconstruction.cpp)
target_include_directories(bench-reconstruction SYSTEM PRIVATE ${OPENSUBDIV_INCLUDE_DIR})
target_link_libraries(bench-reconstruction PRIVATE fires_geometry ${OPENSUBDIV_CPU_LIBRARY} fires_args
                      nlohmann_json::nlohmann_json)

# The "published" part: a node that times PolylineMesh published -> SurfaceMesh received through
# fires-reconstructor (run-published.sh launches published.yaml).
add_executable(bench-reconstruction-published published_main.cpp)
target_link_libraries(bench-reconstruction-published PRIVATE fires_runtime fires_graph_file fires_mesh_codec
                      nlohmann_json::nlohmann_json)
