# Demo nodes: counter (source) -> relay (transform) -> sink (continuity check).
add_library(fires_demo lib/sequence_checker.cpp)
target_include_directories(fires_demo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

foreach(n counter relay sink)
  add_executable(fires-demo-${n} ${n}_main.cpp)
  target_link_libraries(fires-demo-${n} PRIVATE fires_runtime fires_graph_file fires_demo)
endforeach()

fires_doctest(test_demo_lib SOURCES tests/test_sequence_checker.cpp LIBS fires_demo)
