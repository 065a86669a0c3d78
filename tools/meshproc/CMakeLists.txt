# meshproc: mesh info/repair/noise/smooth/compare/curvature on the command line.
add_executable(meshproc main.cpp)
target_link_libraries(meshproc PRIVATE fires_geometry CLI11::CLI11 nlohmann_json::nlohmann_json)
