# The runtime side, in dependency order (docs/architecture.md §3): the node runtime, graph files,
# the recording format, processes and the launcher; then the `fires` CLI. A node executable links
# fires_runtime and fires_graph_file (its entry point reads the graph file), never SQLite or the
# launcher.
add_library(fires_runtime STATIC
  runtime/src/log.cpp
  runtime/src/interface.cpp
  runtime/src/wire.cpp
  runtime/src/buffer_pool.cpp
  runtime/src/endpoints.cpp
  runtime/src/event_loop.cpp
  runtime/src/control_link.cpp
  runtime/src/node.cpp)
target_include_directories(fires_runtime PUBLIC runtime/include)
target_link_libraries(fires_runtime PUBLIC fires_msgs cppzmq spdlog::spdlog fmt::fmt
                                    PRIVATE nlohmann_json::nlohmann_json Threads::Threads)

add_library(fires_graph_file STATIC
  graph_file/src/graph_file.cpp
  graph_file/src/graph_resolve.cpp
  graph_file/src/run_node.cpp)
target_include_directories(fires_graph_file PUBLIC graph_file/include)
target_link_libraries(fires_graph_file PUBLIC fires_runtime yaml-cpp PRIVATE fires_args)

add_library(fires_recording STATIC recording/src/recording_writer.cpp recording/src/recording_reader.cpp)
target_include_directories(fires_recording PUBLIC recording/include)
target_link_libraries(fires_recording PRIVATE fires_runtime SQLite::SQLite3)

add_library(fires_launch STATIC
  launch/src/process.cpp
  launch/src/describe.cpp
  launch/src/launcher.cpp
  launch/src/discovery.cpp
  launch/src/recorder_node.cpp)
target_include_directories(fires_launch PUBLIC launch/include)
target_link_libraries(fires_launch PUBLIC fires_graph_file fires_runtime PRIVATE nlohmann_json::nlohmann_json)

add_executable(fires cli/fires.cpp cli/cmd_launch.cpp cli/cmd_validate.cpp cli/cmd_tap.cpp cli/cmd_topics.cpp
  cli/cmd_latency.cpp cli/cmd_record.cpp cli/cmd_info.cpp cli/cmd_replay.cpp cli/cmd_sketch.cpp cli/stream_common.cpp)
target_link_libraries(fires PRIVATE fires_launch fires_recording fires_args nlohmann_json::nlohmann_json
  fires_sketch fires_mesh_codec)
# `fires sketch` finds config/ in the current directory, else in the source tree it was built from.
target_compile_definitions(fires PRIVATE FIRES_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Unit tests beside their libraries (no process is started; the node tests run nodes on threads).
fires_doctest(test_runtime_event_loop SOURCES runtime/tests/test_event_loop.cpp LIBS fires_runtime TIMEOUT 30)
fires_doctest(test_runtime_node SOURCES runtime/tests/test_node.cpp LIBS fires_runtime fires_graph_file TIMEOUT 60)
fires_doctest(test_runtime_buffer_pool SOURCES runtime/tests/test_buffer_pool.cpp LIBS fires_runtime fires_graph_file
              TIMEOUT 60)
fires_doctest(test_runtime_wire_fuzz SOURCES runtime/tests/test_wire_fuzz.cpp LIBS fires_runtime TIMEOUT 60)
fires_doctest(test_graph_file SOURCES graph_file/tests/test_graph_file.cpp LIBS fires_graph_file TIMEOUT 30)
fires_doctest(test_recording SOURCES recording/tests/test_recording.cpp LIBS fires_recording fires_runtime
              SQLite::SQLite3 TIMEOUT 60)
