# meshproc: mesh info/repair/noise/smooth/compare/curvature on the command line. Each command is
# one cmd_*.cpp file (discovered here) that registers itself; main.cpp dispatches.
file(GLOB meshproc_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(meshproc main.cpp common.cpp ${meshproc_commands})
target_link_libraries(meshproc PRIVATE fires_geometry fires_args nlohmann_json::nlohmann_json)
