add_executable(tip-test tip_test.cpp)
target_link_libraries(tip-test PRIVATE fires_tracking_experiment)
