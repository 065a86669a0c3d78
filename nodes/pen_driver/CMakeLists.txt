# Pen driver: lib/ (decoder, counter tracking, device clock, conversions, buttons — no I/O, no
# ZeroMQ), the device layer (tty and BlueZ RFCOMM, no ZeroMQ) and the node.
add_library(fires_pen_driver STATIC lib/packet_parser.cpp lib/device_clock.cpp lib/imu_convert.cpp lib/buttons.cpp)
target_include_directories(fires_pen_driver PUBLIC lib)
target_link_libraries(fires_pen_driver PUBLIC Eigen3::Eigen)

fires_doctest(test_pen_driver_lib
  SOURCES tests/test_parser.cpp tests/test_counter_clock.cpp tests/test_tilt_buttons.cpp
  LIBS fires_pen_driver fires_pen_sim TIMEOUT 60 LABELS pen)

# Device layer: tty (termios) and BlueZ RFCOMM sockets.
add_library(fires_pen_device STATIC device.cpp)
target_include_directories(fires_pen_device PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fires_pen_device PUBLIC PkgConfig::BLUEZ)

add_executable(fires-pen-driver pen_driver_main.cpp)
target_link_libraries(fires-pen-driver PRIVATE fires_runtime fires_graph_file fires_pen_driver fires_pen_device)

