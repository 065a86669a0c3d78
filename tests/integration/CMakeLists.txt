# Integration tests: real processes started by the real launcher.
set(node_bins fires fires-demo-counter fires-demo-relay fires-demo-sink)
foreach(t launch_demo launch_supervision launch_two_hosts)
  fires_doctest(test_${t} SOURCES test_${t}.cpp LIBS fires_runtime fires_graph_file TIMEOUT 120)
  add_dependencies(test_${t} ${node_bins})
endforeach()
