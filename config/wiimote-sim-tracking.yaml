# The tracking chain on the simulated Wiimote pair of FIRES V1 (thesis §4, §7.1): each Wiimote
# tracks up to 4 blobs on board and reports them at 100 Hz on its 1024×768 grid, so the cameras
# publish BlobList directly (no blob detector). Same pen, same chain as config/sim-tracking.yaml.
#   build/bin/fires launch config/wiimote-sim-tracking.yaml
graph: wiimote-sim-tracking
nodes:
  - id: pensim
    executable: fires-pen-sim
    params:
      link: /tmp/fires-wiimote-tracking-pen.tty
      motion: strokes
      rate_hz: 100
  - id: pen
    executable: fires-pen-driver
    params:
      device: /tmp/fires-wiimote-tracking-pen.tty
      wait_for_device: 10
    outputs: {imu: ImuSample, events: PenEvent}

  - id: wiileft
    executable: fires-camera-capture
    params: {source: wiimote-sim, rig: wiimote-sim, camera: left, motion: strokes}
    outputs: {blobs: BlobList, truth: GroundTruth}
  - id: wiiright
    executable: fires-camera-capture
    params: {source: wiimote-sim, rig: wiimote-sim, camera: right, motion: strokes}
    outputs: {blobs: BlobList, truth: GroundTruth}

  - id: matcher
    executable: fires-stereo-matcher
    # Wiimote centroids are coarse (σ ≈ 1 report px): a wider epipolar gate.
    params: {rig: wiimote-sim, max_epipolar_px: 6.0, sigma_floor_px: 0.5}
    inputs: {left: wiileft/blobs, right: wiiright/blobs, imu: pen/imu}
  - id: triangulator
    executable: fires-triangulator
    params: {rig: wiimote-sim, method: midpoint, max_reprojection_px: 8.0}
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
