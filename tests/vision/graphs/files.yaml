# Test graph: the files source into a recorder.
graph: vision-files
nodes:
  - id: cam
    executable: fires-camera-capture
    params: {source: files, camera: left, files: [/nonexistent/*.png], fps: 20}
  - id: rec
    executable: fires-test-vision-recorder
    params: {out: /tmp/unused.json}
    inputs: {frames: cam/frames}
