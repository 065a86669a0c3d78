# Stereo matcher (thesis §4): lib/ pairs left/right blobs by the epipolar constraint with the
# centroid covariances, orders them along the pen and brings both cameras to one instant along
# the blob tracks (no ZeroMQ); the node maps two BlobLists → StereoMatches.
add_library(fires_stereo_matcher STATIC lib/match.cpp lib/blob_tracker.cpp)
target_include_directories(fires_stereo_matcher PUBLIC lib)
target_link_libraries(fires_stereo_matcher PUBLIC fires_triangulator Eigen3::Eigen)

fires_doctest(test_stereo_matcher_lib SOURCES tests/test_matcher.cpp LIBS fires_stereo_matcher TIMEOUT 60 LABELS tracking)

add_executable(fires-stereo-matcher stereo_matcher_main.cpp)
target_link_libraries(fires-stereo-matcher PRIVATE fires_runtime fires_graph_file fires_stereo_matcher fires_tracking_calibration fires_tracking_msgs)
