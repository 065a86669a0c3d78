# LED identifier (thesis §4.1.2): lib/ labels triangulated points as LEDs 1–4 by their pairwise
# distances and estimates the tip by eq. 4.13 (no ZeroMQ); the node maps LedPoints3D → PenPose.
add_library(fires_led_identifier STATIC lib/identify.cpp)
target_include_directories(fires_led_identifier PUBLIC lib)
target_link_libraries(fires_led_identifier PUBLIC Eigen3::Eigen)

fires_doctest(test_led_identifier_lib SOURCES tests/test_identify.cpp
  LIBS fires_led_identifier fires_stereo_matcher TIMEOUT 120 LABELS tracking)

add_executable(fires-led-identifier led_identifier_main.cpp)
target_link_libraries(fires-led-identifier PRIVATE fires_runtime fires_graph_file fires_led_identifier fires_tracking_msgs)
