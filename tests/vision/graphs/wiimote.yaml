# Test graph: one emulated Wiimote camera into a recorder.
graph: vision-wiimote
nodes:
  - id: wii
    executable: fires-camera-capture
    params: {source: wiimote-sim, rig: wiimote-sim, camera: left, motion: circle, frames: 50}
  - id: rec
    executable: fires-test-vision-recorder
    params: {out: /tmp/unused.json}
    inputs: {blobs: wii/blobs, truth: wii/truth}
