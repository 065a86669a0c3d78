# The iss_editor in a real graph: a scripted stroke player process and the editor process.
add_executable(fires-test-stroke-player stroke_player_main.cpp)
target_link_libraries(fires-test-stroke-player PRIVATE fires_runtime fires_graph_file nlohmann_json::nlohmann_json)

fires_doctest(test_sketch_editor SOURCES test_sketch_editor.cpp LIBS fires_runtime fires_launch TIMEOUT 60)
add_dependencies(test_sketch_editor fires fires-iss-editor fires-test-stroke-player)

# The interaction contract through the real pen simulator, pen driver, smoother and editor
# (test_pen_contract); the poses are the motion's true pose (fires-test-pose-player).
add_executable(fires-test-pose-player pose_player_main.cpp)
target_link_libraries(fires-test-pose-player PRIVATE fires_runtime fires_graph_file fires_motion)
add_executable(fires-test-sketch-observer sketch_observer_main.cpp)
target_link_libraries(fires-test-sketch-observer PRIVATE fires_runtime fires_graph_file nlohmann_json::nlohmann_json)
fires_doctest(test_pen_contract SOURCES test_pen_contract.cpp LIBS fires_runtime fires_launch fires_motion TIMEOUT 120
  LABELS pen)
add_dependencies(test_pen_contract fires fires-pen-sim fires-pen-driver fires-test-pose-player fires-curve-smoother
  fires-iss-editor fires-test-sketch-observer)
# The pen plays in real time: a stall of a few hundred ms from a concurrent heavy test (seen at -j2)
# bunches button packets and breaks a stroke, so it runs alone.
set_tests_properties(test_pen_contract PROPERTIES RUN_SERIAL TRUE)

# config/sim-sketch.yaml launched whole with a scripted pen motion (test_sim_sketch).
set(sim_sketch_bins fires fires-pen-sim fires-pen-driver fires-camera-capture fires-blob-detector fires-stereo-matcher
    fires-triangulator fires-led-identifier fires-kalman-fuser fires-curve-smoother fires-curve-recorder
    fires-iss-editor fires-reconstructor fires-renderer)
fires_doctest(test_sim_sketch SOURCES test_sim_sketch.cpp LIBS fires_runtime fires_launch fires_motion TIMEOUT 150
  LABELS tracking)
add_dependencies(test_sim_sketch ${sim_sketch_bins})
