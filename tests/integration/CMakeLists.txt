# Integration tests: real processes started by the real launcher.
set(node_bins fires fires-demo-counter fires-demo-relay fires-demo-sink)
foreach(t launch_demo launch_supervision launch_two_hosts)
  fires_doctest(test_${t} SOURCES test_${t}.cpp LIBS fires_runtime fires_graph_file TIMEOUT 120)
  add_dependencies(test_${t} ${node_bins})
endforeach()

# The chaos soak's short variant (the tool is an experiment: absent when benchmarks are off).
if(TARGET chaos-soak)
  fires_doctest(test_chaos_soak SOURCES test_chaos_soak.cpp LIBS fires_launch TIMEOUT 200 LABELS tracking)
  add_dependencies(test_chaos_soak chaos-soak fires fires-pen-sim fires-pen-driver fires-camera-capture
                   fires-blob-detector fires-stereo-matcher fires-triangulator fires-led-identifier fires-kalman-fuser
                   fires-curve-smoother fires-curve-recorder)
endif()
