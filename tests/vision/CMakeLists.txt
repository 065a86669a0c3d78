# Vision front end: accuracy of the synthetic rig + blob detector chain, and integration tests
# that launch the real nodes.
fires_doctest(test_blob_accuracy SOURCES test_blob_accuracy.cpp LIBS fires_vision TIMEOUT 120 LABELS vision)

add_executable(fires-test-vision-recorder vision_recorder_main.cpp)
target_link_libraries(fires-test-vision-recorder PRIVATE fires_runtime fires_graph_file nlohmann_json::nlohmann_json)

fires_doctest(test_vision_nodes SOURCES test_vision_nodes.cpp LIBS fires_motion fires_vision_io opencv_imgcodecs TIMEOUT 180 LABELS vision)
add_dependencies(test_vision_nodes fires fires-camera-capture fires-blob-detector fires-test-vision-recorder fires-pen-sim fires-pen-driver)
