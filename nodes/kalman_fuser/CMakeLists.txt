# kalman_fuser (thesis §4.1.4): the stage fires_kalman_fuser (Params; the pitch/roll filter of eqs.
# 4.18–4.21 and the IMU-aided tip filter with dead reckoning, PenFuser over plain structs) and the
# node, PenPose + ImuSample → fused PenPose.
add_library(fires_kalman_fuser STATIC src/orientation_filter.cpp src/pen_fuser.cpp)
target_include_directories(fires_kalman_fuser PUBLIC include)
target_link_libraries(fires_kalman_fuser PUBLIC Eigen3::Eigen)

fires_doctest(test_kalman_fuser SOURCES tests/test_fuser.cpp tests/test_kalman_fuser_params.cpp tests/test_vision_hold.cpp LIBS fires_kalman_fuser fires_motion TIMEOUT 60 LABELS tracking)

add_executable(fires-kalman-fuser kalman_fuser_main.cpp)
target_link_libraries(fires-kalman-fuser PRIVATE fires_runtime fires_graph_file fires_kalman_fuser)
