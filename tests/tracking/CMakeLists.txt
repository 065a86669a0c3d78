# Integration tests of the 3D tracking chain: the real graph, real processes.
set(tracking_bins fires fires-pen-sim fires-pen-driver fires-camera-capture fires-blob-detector fires-stereo-matcher
    fires-triangulator fires-led-identifier fires-kalman-fuser fires-curve-smoother fires-curve-recorder)
fires_doctest(test_sim_tracking SOURCES test_sim_tracking.cpp LIBS fires_runtime fires_launch fires_motion TIMEOUT 150 LABELS tracking)
add_dependencies(test_sim_tracking ${tracking_bins})
