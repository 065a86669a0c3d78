# pen_driver: the device layer fires_pen_device (tty and BlueZ RFCOMM), the stage fires_pen_driver
# (decoder, counter tracking, device clock, conversions, buttons, and the link state machine
# Driver on an injected clock, timers and fd) and the node.
add_library(fires_pen_device STATIC src/device.cpp)
target_include_directories(fires_pen_device PUBLIC include)
target_link_libraries(fires_pen_device PUBLIC PkgConfig::BLUEZ)

add_library(fires_pen_driver STATIC src/packet_parser.cpp src/device_clock.cpp src/imu_convert.cpp src/buttons.cpp
  src/driver.cpp)
target_include_directories(fires_pen_driver PUBLIC include)
target_link_libraries(fires_pen_driver PUBLIC Eigen3::Eigen fires_pen_device fires_msgs)

fires_doctest(test_pen_driver
  SOURCES tests/test_parser.cpp tests/test_counter_clock.cpp tests/test_tilt_buttons.cpp tests/test_buttons.cpp
    tests/test_driver.cpp
  LIBS fires_pen_driver fires_firmware_sim TIMEOUT 60 LABELS pen)

add_executable(fires-pen-driver pen_driver_main.cpp)
target_link_libraries(fires-pen-driver PRIVATE fires_runtime fires_graph_file fires_pen_driver)
