# firmware-sim: the shared pen-motion model (fires_pen_motion, used by the synthetic cameras
# too), the simulated smart-pen firmware (fires_pen_sim: protocol, IMU model, state machine,
# fault injection — no I/O) and the fires-pen-sim executable (pty transport, ground-truth log).
add_library(fires_pen_motion STATIC src/motion.cpp src/motion_file.cpp)
target_include_directories(fires_pen_motion PUBLIC include)
target_link_libraries(fires_pen_motion PUBLIC Eigen3::Eigen PRIVATE yaml-cpp fires_yaml)

add_library(fires_pen_sim STATIC src/imu_model.cpp src/firmware.cpp src/faults.cpp)
target_include_directories(fires_pen_sim PUBLIC include)
target_link_libraries(fires_pen_sim PUBLIC fires_pen_motion)

fires_doctest(test_pen_motion SOURCES tests/test_motion.cpp LIBS fires_pen_motion TIMEOUT 60 LABELS pen)
fires_doctest(test_pen_firmware SOURCES tests/test_firmware.cpp tests/test_imu_model.cpp tests/test_faults.cpp
              LIBS fires_pen_sim TIMEOUT 60 LABELS pen)

# The simulator process: pty transport, ground-truth log, stand-alone loop or node.
add_executable(fires-pen-sim src/sim_main.cpp src/simulator.cpp src/pty_port.cpp)
target_link_libraries(fires-pen-sim PRIVATE fires_pen_sim fires_runtime fires_graph_file CLI11::CLI11)
