# `fires sketch` end to end: a shortened charger session through the whole session graph (real
# processes: pen simulator + driver, synthetic cameras, the tracking chain, editor, reconstructor,
# headless renderer, recorder), and its refusals of bad input.
fires_doctest(test_fires_sketch SOURCES test_fires_sketch.cpp LIBS fires_recording TIMEOUT 240 LABELS sketch)
add_dependencies(test_fires_sketch fires fires-pen-sim fires-pen-driver fires-camera-capture fires-blob-detector
                 fires-stereo-matcher fires-triangulator fires-led-identifier fires-kalman-fuser
                 fires-curve-smoother fires-iss-editor fires-reconstructor fires-renderer)

# `fires sketch --replay` against the live run it replays: same network and surface (docs/sessions.md "Replay").
fires_doctest(test_sketch_replay SOURCES test_sketch_replay.cpp LIBS fires_recording TIMEOUT 240 LABELS sketch)
add_dependencies(test_sketch_replay fires fires-pen-sim fires-pen-driver fires-camera-capture fires-blob-detector
                 fires-stereo-matcher fires-triangulator fires-led-identifier fires-kalman-fuser
                 fires-curve-smoother fires-iss-editor fires-reconstructor fires-renderer)
