# vision: the camera side as a library peer of geometry/ (docs/architecture.md §3), no ZeroMQ, no
# runtime. fires_vision: camera model, stereo rig and its calibration file, stereo calibration
# (Zhang's method), rig files, spot renderer, synthetic scene and cameras, Wiimote emulation, blob
# detector. fires_vision_io: the image sources that touch devices and files (V4L2, image/video
# files, a real Wiimote), kept apart so that nodes without a camera do not link them.
add_library(fires_vision STATIC
  src/camera_model.cpp src/stereo_rig.cpp src/triangulation.cpp src/epipolar_match.cpp src/rig.cpp src/stereo_calibration.cpp
  src/spot_renderer.cpp src/synthetic_scene.cpp src/synthetic_camera.cpp src/wiimote.cpp src/blob_detector.cpp)
target_include_directories(fires_vision PUBLIC include)
target_compile_definitions(fires_vision PRIVATE FIRES_CONFIG_SOURCE_DIR="${CMAKE_SOURCE_DIR}/config")
target_link_libraries(fires_vision PUBLIC Eigen3::Eigen opencv_core fires_motion
  PRIVATE opencv_calib3d opencv_imgproc yaml-cpp fires_yaml)

add_library(fires_vision_io STATIC src/v4l2_capture.cpp src/file_source.cpp src/wiimote_device.cpp)
target_include_directories(fires_vision_io PUBLIC include)
target_link_libraries(fires_vision_io PUBLIC opencv_core PRIVATE opencv_imgcodecs opencv_imgproc opencv_videoio)
# A real Wiimote through libxwiimote (Debian libxwiimote-dev, installed by tools/setup.sh); without
# it the camera_capture `wiimote` source exits 2 saying it is not built in.
find_path(XWIIMOTE_INCLUDE_DIR xwiimote.h)
find_library(XWIIMOTE_LIBRARY xwiimote)
if(XWIIMOTE_INCLUDE_DIR AND XWIIMOTE_LIBRARY)
  target_compile_definitions(fires_vision_io PUBLIC FIRES_HAVE_XWIIMOTE=1)
  target_include_directories(fires_vision_io PRIVATE ${XWIIMOTE_INCLUDE_DIR})
  target_link_libraries(fires_vision_io PRIVATE ${XWIIMOTE_LIBRARY})
else()
  message(STATUS "libxwiimote not found: the camera_capture `wiimote` source is not built")
endif()

fires_doctest(test_camera_model SOURCES tests/test_camera_model.cpp LIBS fires_vision opencv_calib3d TIMEOUT 60 LABELS vision)
fires_doctest(test_triangulation SOURCES tests/test_triangulation.cpp LIBS fires_vision TIMEOUT 60 LABELS vision tracking)
fires_doctest(test_epipolar_match SOURCES tests/test_epipolar_match.cpp LIBS fires_vision TIMEOUT 60 LABELS vision tracking)
fires_doctest(test_synthetic SOURCES tests/test_synthetic.cpp LIBS fires_vision TIMEOUT 60 LABELS vision)
fires_doctest(test_blob_detector SOURCES tests/test_blob_detector.cpp LIBS fires_vision opencv_imgproc TIMEOUT 60 LABELS vision)
fires_doctest(test_sources SOURCES tests/test_sources.cpp LIBS fires_vision_io opencv_imgcodecs opencv_imgproc opencv_videoio TIMEOUT 60 LABELS vision)
