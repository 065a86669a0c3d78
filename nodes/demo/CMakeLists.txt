# Demo nodes: counter (source) -> relay (transform) -> sink (continuity check, fires_demo).
add_library(fires_demo STATIC src/sequence_checker.cpp)
target_include_directories(fires_demo PUBLIC include)

foreach(n counter relay sink)
  add_executable(fires-demo-${n} ${n}_main.cpp)
  target_link_libraries(fires-demo-${n} PRIVATE fires_runtime fires_graph_file fires_demo)
endforeach()

fires_doctest(test_demo SOURCES tests/test_sequence_checker.cpp LIBS fires_demo)
