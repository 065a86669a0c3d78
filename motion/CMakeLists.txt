# motion: the scripted pen motion (fires_motion) that the synthetic cameras (vision/) and the pen
# simulator (nodes/pen_sim, firmware-sim/) both play, so images and IMU describe one movement.
add_library(fires_motion STATIC src/motion.cpp src/motion_file.cpp src/session.cpp src/session_file.cpp
                         src/bottle.cpp)
target_include_directories(fires_motion PUBLIC include)
target_link_libraries(fires_motion PUBLIC Eigen3::Eigen PRIVATE yaml-cpp fires_yaml)

fires_doctest(test_motion SOURCES tests/test_motion.cpp LIBS fires_motion TIMEOUT 60 LABELS pen)
fires_doctest(test_session SOURCES tests/test_session.cpp LIBS fires_motion TIMEOUT 60 LABELS pen)
