# The runtime every node links (fires_graph) and the `fires` CLI.
add_library(fires_graph
  src/log.cpp
  src/interface.cpp
  src/graph_file.cpp
  src/graph_resolve.cpp
  src/process.cpp
  src/wire.cpp
  src/node.cpp
  src/launcher.cpp
  src/discovery.cpp
  src/recording.cpp
  src/recorder_node.cpp)
target_include_directories(fires_graph PUBLIC include)
target_link_libraries(fires_graph PUBLIC fires_msgs cppzmq yaml-cpp spdlog::spdlog fmt::fmt
                                  PRIVATE nlohmann_json::nlohmann_json Threads::Threads SQLite::SQLite3)

add_executable(fires cli/fires.cpp cli/cmd_launch.cpp cli/cmd_validate.cpp cli/cmd_tap.cpp cli/cmd_topics.cpp
  cli/cmd_latency.cpp cli/cmd_record.cpp cli/cmd_info.cpp cli/cmd_replay.cpp cli/stream_common.cpp)
target_link_libraries(fires PRIVATE fires_graph CLI11::CLI11 nlohmann_json::nlohmann_json)

# Header-only helper for readers of hand-written YAML files (rigs, scenes, motion scripts): errors
# as "FILE:LINE: what". Kept apart from fires_graph so libraries without the runtime can use it.
add_library(fires_yaml_context INTERFACE)
target_include_directories(fires_yaml_context INTERFACE yaml/include)
target_link_libraries(fires_yaml_context INTERFACE yaml-cpp)
