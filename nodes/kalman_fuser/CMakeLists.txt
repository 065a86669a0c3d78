# Kalman fuser (thesis §4.1.4): lib/ holds the pitch/roll filter of eqs. 4.18–4.21 and the
# IMU-aided tip filter with dead reckoning (no ZeroMQ); the node maps PenPose + ImuSample →
# fused PenPose.
add_library(fires_kalman_fuser STATIC lib/orientation_filter.cpp lib/pen_fuser.cpp)
target_include_directories(fires_kalman_fuser PUBLIC lib)
target_link_libraries(fires_kalman_fuser PUBLIC Eigen3::Eigen)

fires_doctest(test_kalman_fuser_lib SOURCES tests/test_fuser.cpp
  LIBS fires_kalman_fuser fires_pen_motion TIMEOUT 60 LABELS tracking)

add_executable(fires-kalman-fuser kalman_fuser_main.cpp)
target_link_libraries(fires-kalman-fuser PRIVATE fires_runtime fires_graph_file fires_kalman_fuser fires_tracking_msgs)
