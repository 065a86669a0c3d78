# blob_detector: bright spots → sub-pixel centroids (BlobList). Library fires_blob_detector (no
# I/O), node fires-blob-detector.
add_library(fires_blob_detector STATIC lib/blob_detector.cpp)
target_include_directories(fires_blob_detector PUBLIC lib)
target_link_libraries(fires_blob_detector PUBLIC Eigen3::Eigen opencv_core PRIVATE opencv_imgproc)

add_executable(fires-blob-detector blob_detector_main.cpp)
target_link_libraries(fires-blob-detector PRIVATE fires_runtime fires_graph_file fires_blob_detector)

fires_doctest(test_blob_detector SOURCES tests/test_blob_detector.cpp LIBS fires_blob_detector fires_camera_sim opencv_imgproc TIMEOUT 60 LABELS vision)
