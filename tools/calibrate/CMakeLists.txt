# calibrate: stereo calibration (Zhang's method through OpenCV) → OpenCV FileStorage YAML.
add_library(fires_stereo_calibration STATIC lib/stereo_calibration.cpp)
target_include_directories(fires_stereo_calibration PUBLIC lib)
target_link_libraries(fires_stereo_calibration PUBLIC fires_vision_model opencv_core PRIVATE opencv_calib3d opencv_imgproc)

add_executable(calibrate calibrate_main.cpp)
target_link_libraries(calibrate PRIVATE fires_stereo_calibration fires_camera_io opencv_imgcodecs CLI11::CLI11 nlohmann_json::nlohmann_json)

fires_doctest(test_calibrate SOURCES tests/test_calibrate.cpp LIBS fires_stereo_calibration fires_graph opencv_imgcodecs TIMEOUT 180 LABELS vision)
add_dependencies(test_calibrate calibrate)
