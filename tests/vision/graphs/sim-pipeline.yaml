# Test graph: the synthetic minoru-sim pair and two blob detectors into a recorder.
graph: vision-sim-pipeline
nodes:
  - id: cam_left
    executable: fires-camera-capture
    params: {source: synthetic, rig: minoru-sim, camera: left, motion: circle, frames: 30}
  - id: cam_right
    executable: fires-camera-capture
    params: {source: synthetic, rig: minoru-sim, camera: right, motion: circle, frames: 30}
  - id: blob_left
    executable: fires-blob-detector
    params: {electrons_per_dn: 10}
    inputs: {frames: cam_left/frames}
  - id: blob_right
    executable: fires-blob-detector
    params: {electrons_per_dn: 10}
    inputs: {frames: cam_right/frames}
  - id: rec
    executable: fires-test-vision-recorder
    params: {out: /tmp/unused.json}
    inputs:
      frames: cam_left/frames
      frames_b: cam_right/frames
      blobs: blob_left/blobs
      blobs_b: blob_right/blobs
      truth: cam_left/truth
      truth_b: cam_right/truth
