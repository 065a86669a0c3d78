# pen_sim: the simulated smart pen as a process (fires_pen_sim): the firmware simulation of
# firmware-sim/ behind a pseudo-terminal, UART pacing, link drops and the ground-truth log, driven
# by an external event loop.
add_library(fires_pen_sim STATIC src/simulator.cpp src/pty_port.cpp)
target_include_directories(fires_pen_sim PUBLIC include)
target_link_libraries(fires_pen_sim PUBLIC fires_firmware_sim fires_motion)
