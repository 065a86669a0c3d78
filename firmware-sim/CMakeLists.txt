# firmware-sim: the simulated smart-pen firmware (fires_firmware_sim: protocol, IMU model, power
# and streaming state machine, fault injection — no I/O). The process around it (pty transport,
# ground-truth log, the fires-pen-sim node) is nodes/pen_sim; the motion it plays is motion/.
add_library(fires_firmware_sim STATIC src/imu_model.cpp src/firmware.cpp src/faults.cpp)
target_include_directories(fires_firmware_sim PUBLIC include)
target_link_libraries(fires_firmware_sim PUBLIC fires_motion)

fires_doctest(test_firmware_sim SOURCES tests/test_firmware.cpp tests/test_imu_model.cpp tests/test_faults.cpp
              LIBS fires_firmware_sim TIMEOUT 60 LABELS pen)

