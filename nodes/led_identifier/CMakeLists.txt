# led_identifier (thesis §4.1.2): the stage fires_led_identifier (labels triangulated points as LEDs
# 1–4 by their pairwise distances, eq. 4.13 tip; Params, LedIdentifier::process) and the node,
# LedPoints3D → PenPose.
add_library(fires_led_identifier STATIC src/identify.cpp src/led_identifier.cpp)
target_include_directories(fires_led_identifier PUBLIC include)
target_link_libraries(fires_led_identifier PUBLIC Eigen3::Eigen)

fires_doctest(test_led_identifier SOURCES tests/test_identify.cpp tests/test_led_identifier.cpp LIBS fires_led_identifier fires_vision TIMEOUT 120 LABELS tracking)

add_executable(fires-led-identifier led_identifier_main.cpp)
target_link_libraries(fires-led-identifier PRIVATE fires_runtime fires_graph_file fires_led_identifier)
