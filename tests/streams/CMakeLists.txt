# Stream tools (issue 3): integration tests that start the real launcher, recorder, replay and tap
# processes (the recording storage's own tests are in graph/recording/tests).
set(stream_bins fires fires-demo-counter fires-demo-relay fires-demo-sink)
foreach(t record_replay stream_tools)
  fires_doctest(test_${t} SOURCES test_${t}.cpp LIBS fires_graph_file fires_recording SQLite::SQLite3 TIMEOUT 180)
  add_dependencies(test_${t} ${stream_bins})
endforeach()
# It checks replay timing to 2 ms (p95): no other test beside it.
set_tests_properties(test_record_replay PROPERTIES RUN_SERIAL TRUE)
fires_doctest(test_stream_graph SOURCES test_stream_graph.cpp LIBS fires_graph_file fires_recording fires_launch TIMEOUT 60)
add_dependencies(test_stream_graph fires fires-demo-counter fires-demo-relay fires-demo-sink)
