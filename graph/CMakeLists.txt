# The runtime side, in dependency order (docs/architecture.md §3): the node runtime, graph files,
# the recording format, processes and the launcher; then the `fires` CLI.
#
# TEMPORARY (until the runtime no longer includes graph files): runtime, graph_file and launch are
# compiled as one library, fires_runtime_all, and the three targets are its names. Link the name
# of what you include; the split into separate libraries changes no user.
add_library(fires_runtime_all STATIC
  runtime/src/log.cpp
  runtime/src/interface.cpp
  runtime/src/wire.cpp
  runtime/src/event_loop.cpp
  runtime/src/node.cpp
  graph_file/src/graph_file.cpp
  graph_file/src/graph_resolve.cpp
  graph_file/src/run_node.cpp
  launch/src/process.cpp
  launch/src/launcher.cpp
  launch/src/discovery.cpp
  launch/src/recorder_node.cpp)
target_include_directories(fires_runtime_all PUBLIC runtime/include graph_file/include launch/include)
target_link_libraries(fires_runtime_all PUBLIC fires_msgs cppzmq yaml-cpp spdlog::spdlog fmt::fmt
                                        PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
foreach(lib fires_runtime fires_graph_file fires_launch)
  add_library(${lib} INTERFACE)
  target_link_libraries(${lib} INTERFACE fires_runtime_all)
endforeach()

add_library(fires_recording STATIC recording/src/recording.cpp)
target_include_directories(fires_recording PUBLIC recording/include)
target_link_libraries(fires_recording PUBLIC fires_runtime PRIVATE SQLite::SQLite3)

add_executable(fires cli/fires.cpp cli/cmd_launch.cpp cli/cmd_validate.cpp cli/cmd_tap.cpp cli/cmd_topics.cpp
  cli/cmd_latency.cpp cli/cmd_record.cpp cli/cmd_info.cpp cli/cmd_replay.cpp cli/stream_common.cpp)
target_link_libraries(fires PRIVATE fires_launch fires_recording CLI11::CLI11 nlohmann_json::nlohmann_json)

# Unit tests beside their libraries.
fires_doctest(test_runtime_event_loop SOURCES runtime/tests/test_event_loop.cpp LIBS fires_runtime TIMEOUT 30)
