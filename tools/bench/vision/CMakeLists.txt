add_executable(bench-vision bench_vision.cpp)
target_link_libraries(bench-vision PRIVATE fires_vision opencv_imgproc opencv_features2d)
