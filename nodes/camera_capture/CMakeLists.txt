# camera_capture: one camera as a node (V4L2, files, one camera of a simulated rig, an emulated or
# real Wiimote); the sources are fires::vision's.
add_executable(fires-camera-capture camera_capture_main.cpp)
target_link_libraries(fires-camera-capture PRIVATE fires_graph fires_vision fires_vision_io)
