# blob_detector: the stage fires_blob_detector (Params; frame check; the detector itself is
# fires::vision's BlobDetector) and the node, CameraFrame → BlobList.
add_library(fires_blob_detector STATIC src/blob_detector.cpp)
target_include_directories(fires_blob_detector PUBLIC include)
target_link_libraries(fires_blob_detector PUBLIC fires_vision)

fires_doctest(test_blob_detector_stage SOURCES tests/test_blob_detector_stage.cpp LIBS fires_blob_detector TIMEOUT 60 LABELS vision)

add_executable(fires-blob-detector blob_detector_main.cpp)
target_link_libraries(fires-blob-detector PRIVATE fires_runtime fires_graph_file fires_blob_detector)
