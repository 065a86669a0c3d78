# Test graph: one V4L2 camera into a recorder (the device is set by the test).
graph: vision-v4l2
nodes:
  - id: cam
    executable: fires-camera-capture
    params: {source: v4l2, camera: left, device: /dev/video0, frames: 20}
  - id: rec
    executable: fires-test-vision-recorder
    params: {out: /tmp/unused.json}
    inputs: {frames: cam/frames}
