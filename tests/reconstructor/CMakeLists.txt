# The reconstructor node as a real process under the launcher: a test source of sphere networks,
# a recorder of surfaces and reports, and the burst test.
foreach(n network-source surface-recorder)
  string(REPLACE "-" "_" src ${n})
  add_executable(fires-test-${n} ${src}_main.cpp)
  target_link_libraries(fires-test-${n} PRIVATE fires_runtime fires_graph_file fires_mesh_codec
                        nlohmann_json::nlohmann_json)
endforeach()

fires_doctest(test_reconstructor_node SOURCES test_reconstructor_node.cpp LIBS fires_reconstructor fires_test_process TIMEOUT 300)
add_dependencies(test_reconstructor_node fires fires-reconstructor fires-test-network-source
                 fires-test-surface-recorder)
