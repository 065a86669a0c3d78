# pen_sim: the simulated smart pen as a process — the stage fires_pen_sim (Params of every option,
# the Simulator: the firmware simulation of firmware-sim/ behind a pseudo-terminal, UART pacing,
# link drops and the ground-truth log, driven by an external event loop) and fires-pen-sim
# (stand-alone or as a graph node).
add_library(fires_pen_sim STATIC src/simulator.cpp src/pty_port.cpp src/pen_sim.cpp src/messages.cpp)
target_include_directories(fires_pen_sim PUBLIC include)
target_link_libraries(fires_pen_sim PUBLIC fires_firmware_sim fires_motion fires_msgs)

fires_doctest(test_pen_sim SOURCES tests/test_pen_sim.cpp LIBS fires_pen_sim TIMEOUT 60 LABELS pen)

add_executable(fires-pen-sim pen_sim_main.cpp)
target_link_libraries(fires-pen-sim PRIVATE fires_pen_sim fires_runtime fires_graph_file fires_args)
