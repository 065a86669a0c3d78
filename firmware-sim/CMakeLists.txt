# firmware-sim: the shared pen-motion model (fires_pen_motion, used by the synthetic cameras
# too), the simulated smart-pen firmware and the fires-pen-sim executable.
add_library(fires_pen_motion STATIC src/motion.cpp src/motion_file.cpp)
target_include_directories(fires_pen_motion PUBLIC include)
target_link_libraries(fires_pen_motion PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)

fires_doctest(test_pen_motion SOURCES tests/test_motion.cpp LIBS fires_pen_motion TIMEOUT 60 LABELS pen)
