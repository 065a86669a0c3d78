# Shared parts of the tracking experiments (thesis §7.1): working volume, in-process rig
# (renderer + blob detector / Wiimote emulation), the chain's stages, statistics, plots.
add_library(fires_tracking_experiment STATIC tracking_experiment.cpp)
target_include_directories(fires_tracking_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fires_tracking_experiment PUBLIC
  fires_vision fires_stereo_matcher fires_triangulator fires_led_identifier fires_motion fires_runtime
  CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
