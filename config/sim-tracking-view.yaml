# The simulated 3D tracking chain of config/sim-tracking.yaml (same nodes, same parameters) plus the
# live view (nodes/renderer): both camera images picture-in-picture with their blobs, the
# triangulated points, the pen and its tip's trail, the stroke being drawn, the finished curves
# (red; sharp ones blue) and the simulator's true tip. sim-tracking.yaml itself stays
# renderer-free (the latency test, the chaos soak and CI launch it).
#   build/bin/fires launch config/sim-tracking-view.yaml                  # a window; N: navigation by the pen
#   build/bin/fires launch config/sim-tracking-view.yaml --set renderer.headless=true \
#       --set renderer.out_dir=/tmp/view                                 # no display: PNGs (final.png at the end)
graph: sim-tracking-view
nodes:
  - id: pensim
    executable: fires-pen-sim
    params:
      link: /tmp/fires-sim-tracking-view-pen.tty
      motion: strokes
      rate_hz: 100
  - id: pen
    executable: fires-pen-driver
    params:
      device: /tmp/fires-sim-tracking-view-pen.tty
      wait_for_device: 10
    outputs: {imu: ImuSample, events: PenEvent}

  - id: camleft
    executable: fires-camera-capture
    params: {source: synthetic, rig: minoru-sim, camera: left, motion: strokes}
    outputs: {frames: CameraFrame, truth: GroundTruth}
  - id: camright
    executable: fires-camera-capture
    params: {source: synthetic, rig: minoru-sim, camera: right, motion: strokes}
    outputs: {frames: CameraFrame, truth: GroundTruth}
  - id: blobleft
    executable: fires-blob-detector
    params: {electrons_per_dn: 10}
    inputs: {frames: camleft/frames}
  - id: blobright
    executable: fires-blob-detector
    params: {electrons_per_dn: 10}
    inputs: {frames: camright/frames}

  - id: matcher
    executable: fires-stereo-matcher
    params: {rig: minoru-sim}
    inputs: {left: blobleft/blobs, right: blobright/blobs, imu: pen/imu}
  - id: triangulator
    executable: fires-triangulator
    params: {rig: minoru-sim, method: midpoint}
    inputs: {matches: matcher/matches}
  - id: identifier
    executable: fires-led-identifier
    inputs: {points: triangulator/points}
  - id: fuser
    executable: fires-kalman-fuser
    inputs: {vision: identifier/pose, imu: pen/imu}
  - id: smoother
    executable: fires-curve-smoother
    inputs: {pose: fuser/pose, events: pen/events}
  - id: recorder
    executable: fires-curve-recorder
    params: {path: curves.jsonl}
    inputs: {curves: smoother/curves, strokes: smoother/strokes}
  - id: renderer
    executable: fires-renderer
    params: {headless: false, fps: 30}
    inputs:
      left_frames: camleft/frames
      right_frames: camright/frames
      left_blobs: blobleft/blobs
      right_blobs: blobright/blobs
      points: triangulator/points
      pose: fuser/pose
      preview: smoother/preview
      curves: smoother/curves
      truth: camleft/truth
      events: pen/events
