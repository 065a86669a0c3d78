# blob_detector: bright spots → sub-pixel centroids (BlobList); the detector is fires::vision's.
add_executable(fires-blob-detector blob_detector_main.cpp)
target_link_libraries(fires-blob-detector PRIVATE fires_graph fires_vision)
