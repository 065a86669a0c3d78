add_executable(bar-test bar_test.cpp)
target_link_libraries(bar-test PRIVATE fires_tracking_experiment)
