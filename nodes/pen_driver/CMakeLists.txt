# pen_driver: the stage fires_pen_driver (decoder, counter tracking, device clock, conversions,
# buttons — no I/O), the device layer fires_pen_device (tty and BlueZ RFCOMM) and the node.
add_library(fires_pen_driver STATIC src/packet_parser.cpp src/device_clock.cpp src/imu_convert.cpp src/buttons.cpp)
target_include_directories(fires_pen_driver PUBLIC include)
target_link_libraries(fires_pen_driver PUBLIC Eigen3::Eigen)

fires_doctest(test_pen_driver
  SOURCES tests/test_parser.cpp tests/test_counter_clock.cpp tests/test_tilt_buttons.cpp
  LIBS fires_pen_driver fires_firmware_sim TIMEOUT 60 LABELS pen)

# Device layer: tty (termios) and BlueZ RFCOMM sockets.
add_library(fires_pen_device STATIC src/device.cpp)
target_include_directories(fires_pen_device PUBLIC include)
target_link_libraries(fires_pen_device PUBLIC PkgConfig::BLUEZ)

add_executable(fires-pen-driver pen_driver_main.cpp)
target_link_libraries(fires-pen-driver PRIVATE fires_graph fires_pen_driver fires_pen_device)
