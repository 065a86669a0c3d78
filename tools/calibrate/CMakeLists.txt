# calibrate: stereo calibration (Zhang's method, fires::vision's stereo_calibration) → OpenCV
# FileStorage YAML.
add_executable(calibrate calibrate_main.cpp)
target_link_libraries(calibrate PRIVATE fires_vision fires_vision_io opencv_imgcodecs fires_args nlohmann_json::nlohmann_json)

# The sanitizer build renders the views ≈ 10× slower (the test uses 10 views there, 25 here).
if(FIRES_SANITIZE)
  set(_calibrate_timeout 600)
else()
  set(_calibrate_timeout 180)
endif()
fires_doctest(test_calibrate SOURCES tests/test_calibrate.cpp LIBS fires_vision fires_launch opencv_imgcodecs TIMEOUT ${_calibrate_timeout} LABELS vision)
add_dependencies(test_calibrate calibrate)
