# camera_capture: camera models, rigs and calibrations (fires_vision_model, reused by the 3D
# tracking nodes), the synthetic rig and Wiimote emulation (fires_camera_sim), V4L2 and file
# sources (fires_camera_io), and the node fires-camera-capture.
add_library(fires_vision_model STATIC lib/camera_model.cpp lib/rig.cpp lib/calibration.cpp)
target_include_directories(fires_vision_model PUBLIC lib)
target_compile_definitions(fires_vision_model PRIVATE FIRES_CONFIG_SOURCE_DIR="${CMAKE_SOURCE_DIR}/config")
target_link_libraries(fires_vision_model PUBLIC Eigen3::Eigen PRIVATE opencv_core opencv_calib3d yaml-cpp fires_yaml)

add_library(fires_camera_sim STATIC lib/spot_renderer.cpp lib/synthetic_scene.cpp lib/synthetic_camera.cpp lib/wiimote.cpp)
target_link_libraries(fires_camera_sim PUBLIC fires_vision_model fires_pen_motion PRIVATE yaml-cpp fires_yaml)

add_library(fires_camera_io STATIC lib/v4l2_capture.cpp lib/file_source.cpp lib/wiimote_device.cpp)
target_include_directories(fires_camera_io PUBLIC lib)
target_link_libraries(fires_camera_io PUBLIC opencv_core PRIVATE opencv_imgcodecs opencv_imgproc opencv_videoio)
# A real Wiimote through libxwiimote (Debian libxwiimote-dev, installed by tools/setup.sh); without
# it the `wiimote` source exits 2 saying it is not built in.
find_path(XWIIMOTE_INCLUDE_DIR xwiimote.h)
find_library(XWIIMOTE_LIBRARY xwiimote)
if(XWIIMOTE_INCLUDE_DIR AND XWIIMOTE_LIBRARY)
  target_compile_definitions(fires_camera_io PUBLIC FIRES_HAVE_XWIIMOTE=1)
  target_include_directories(fires_camera_io PRIVATE ${XWIIMOTE_INCLUDE_DIR})
  target_link_libraries(fires_camera_io PRIVATE ${XWIIMOTE_LIBRARY})
else()
  message(STATUS "libxwiimote not found: the camera_capture `wiimote` source is not built")
endif()

fires_doctest(test_camera_model SOURCES tests/test_camera_model.cpp LIBS fires_vision_model opencv_calib3d TIMEOUT 60 LABELS vision)
fires_doctest(test_synthetic SOURCES tests/test_synthetic.cpp LIBS fires_camera_sim TIMEOUT 60 LABELS vision)

add_executable(fires-camera-capture camera_capture_main.cpp)
target_link_libraries(fires-camera-capture PRIVATE fires_runtime fires_graph_file fires_camera_sim fires_camera_io)
fires_doctest(test_sources SOURCES tests/test_sources.cpp LIBS fires_camera_io opencv_imgcodecs opencv_imgproc opencv_videoio TIMEOUT 60 LABELS vision)
