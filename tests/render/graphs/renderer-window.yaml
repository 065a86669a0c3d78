# The renderer's window (headless: false) on an X server (tests/render/test_renderer_window.cpp): a
# scene source publishes a sphere surface, a square boundary and a chord; the renderer draws them in
# its window and, when it stops, writes final.png read back from the window.
graph: renderer-window
# On SIGINT the renderer reads its last frame back from the window and writes final.png/.json after
# the stop; the default stop_timeout (1.5 s) could kill it mid-write on a loaded machine while the
# launch still exits 0 (see renderer-editor.yaml). The test judges the frame, not the stop time.
stop_timeout: 30
nodes:
  - id: source
    executable: fires-test-scene-source
  - id: renderer
    executable: fires-renderer
    params: {headless: false, fps: 20, width: 640, height: 480}
    inputs: {curves: source/curves, surface: source/surface}
