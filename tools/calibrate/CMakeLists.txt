# calibrate: stereo calibration (Zhang's method through OpenCV) → OpenCV FileStorage YAML.
add_library(fires_stereo_calibration STATIC lib/stereo_calibration.cpp)
target_include_directories(fires_stereo_calibration PUBLIC lib)
target_link_libraries(fires_stereo_calibration PUBLIC fires_vision_model opencv_core PRIVATE opencv_calib3d opencv_imgproc)

add_executable(calibrate calibrate_main.cpp)
target_link_libraries(calibrate PRIVATE fires_stereo_calibration fires_camera_io opencv_imgcodecs CLI11::CLI11 nlohmann_json::nlohmann_json)

# The sanitizer build renders the views ≈ 10× slower (the test uses 10 views there, 25 here).
if(FIRES_SANITIZE)
  set(_calibrate_timeout 600)
else()
  set(_calibrate_timeout 180)
endif()
fires_doctest(test_calibrate SOURCES tests/test_calibrate.cpp LIBS fires_stereo_calibration opencv_imgcodecs TIMEOUT ${_calibrate_timeout} LABELS vision)
add_dependencies(test_calibrate calibrate)
