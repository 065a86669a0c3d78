# Deformation benchmark (tools/bench/deformation/README.md): our driver, built by default, and the
# CGAL 5.5 Surface_mesh_deformation peer (ARAP, SR-ARAP), EXCLUDE_FROM_ALL — it takes a minute or
# two to compile and is built by run.sh.
add_executable(deformation-bench deformation_bench.cpp)
target_link_libraries(deformation-bench PRIVATE fires_geometry fires_args nlohmann_json::nlohmann_json)

find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(deformation-peer-cgal EXCLUDE_FROM_ALL cgal_arap.cpp)
  target_link_libraries(deformation-peer-cgal PRIVATE CGAL::CGAL Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_compile_definitions(deformation-peer-cgal PRIVATE CGAL_EIGEN3_ENABLED)
endif()
