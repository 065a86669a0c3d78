# The CGAL peer of the remeshing benchmark: slow to compile (CGAL headers), so it is not part of
# the default build; tools/bench/remeshing/remeshing_bench.sh builds it.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(fires-bench-remesh-cgal EXCLUDE_FROM_ALL cgal_peer.cpp)
  target_link_libraries(fires-bench-remesh-cgal PRIVATE CGAL::CGAL)
  set_target_properties(fires-bench-remesh-cgal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
