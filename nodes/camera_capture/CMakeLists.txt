# camera_capture: the stage fires_camera_capture (Params, the simulation and frame schedule of the
# simulated sources, source options, frame / ground-truth / blob-list messages; the sources are
# fires::vision's) and the node fires-camera-capture.
add_library(fires_camera_capture STATIC src/camera_capture.cpp src/messages.cpp src/capture.cpp)
target_include_directories(fires_camera_capture PUBLIC include)
target_link_libraries(fires_camera_capture PUBLIC fires_vision fires_vision_io fires_motion fires_msgs)

fires_doctest(test_camera_capture SOURCES tests/test_camera_capture.cpp LIBS fires_camera_capture TIMEOUT 60 LABELS vision)

add_executable(fires-camera-capture camera_capture_main.cpp)
target_link_libraries(fires-camera-capture PRIVATE fires_runtime fires_graph_file fires_camera_capture)
