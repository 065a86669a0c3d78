# stereo_matcher (thesis §4, §4.1.3): the stage fires_stereo_matcher (Params, blob tracks and
# desynchronisation compensation, frame pairing, ordering prior; the epipolar matching itself is
# fires::vision's) and the node, two BlobLists → StereoMatches.
add_library(fires_stereo_matcher STATIC src/stereo_matcher.cpp src/blob_tracker.cpp)
target_include_directories(fires_stereo_matcher PUBLIC include)
target_link_libraries(fires_stereo_matcher PUBLIC fires_vision Eigen3::Eigen)

fires_doctest(test_stereo_matcher SOURCES tests/test_stereo_matcher.cpp LIBS fires_stereo_matcher TIMEOUT 60 LABELS tracking)
# The vision tests' rigs and LED layout (vision/tests/rigs.hpp), shared as a header-only fixture.
target_include_directories(test_stereo_matcher PRIVATE ${CMAKE_SOURCE_DIR}/vision/tests)

add_executable(fires-stereo-matcher stereo_matcher_main.cpp)
target_link_libraries(fires-stereo-matcher PRIVATE fires_runtime fires_graph_file fires_stereo_matcher)
