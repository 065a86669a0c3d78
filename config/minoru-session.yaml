# The main job on the real hardware of FIRES V2 (thesis §4, §7.2): config/minoru-tracking.yaml's
# chain — a Minoru stereo webcam (two V4L2 devices, 640×480 at 15 Hz, IR-pass filters) with blob
# detectors, and the smart pen over Bluetooth SPP (/dev/rfcomm0, nodes/pen_driver/README.md) — plus
# the ISS editor, the reconstructor and the renderer's window: config/sim-session.yaml on the rig.
# Calibrate the pair first (thesis §4.1.1, Zhang; tools/calibrate):
#   build/bin/calibrate ... -o config/calib/minoru.yaml
#   build/bin/fires validate config/minoru-session.yaml
#   build/bin/fires launch config/minoru-session.yaml --record session/recording.db   # Ctrl-C ends it
# A person draws, so nothing ends by itself: Ctrl-C stops the graph (the editor has autosaved the
# session after every edit). Paths are relative to the directory the launcher runs in.
graph: minoru-session
nodes:
  - id: pen
    executable: fires-pen-driver
    params:
      device: /dev/rfcomm0
      wait_for_device: 30
    outputs: {imu: ImuSample, events: PenEvent}

  - id: camleft
    executable: fires-camera-capture
    params:
      source: v4l2
      camera: left
      device: /dev/video0
      width: 640
      height: 480
      fps: 15
      controls: [auto_exposure=1, exposure_time_absolute=40]
    outputs: {frames: CameraFrame}
  - id: camright
    executable: fires-camera-capture
    params:
      source: v4l2
      camera: right
      device: /dev/video1
      width: 640
      height: 480
      fps: 15
      controls: [auto_exposure=1, exposure_time_absolute=40]
    outputs: {frames: CameraFrame}
  - id: blobleft
    executable: fires-blob-detector
    inputs: {frames: camleft/frames}
  - id: blobright
    executable: fires-blob-detector
    inputs: {frames: camright/frames}

  - id: matcher
    executable: fires-stereo-matcher
    # A real calibration leaves ~0.2–0.5 px of epipolar error: a wider floor than the simulation.
    params: {calibration: config/calib/minoru.yaml, sigma_floor_px: 0.3, max_epipolar_px: 3.0}
    inputs: {left: blobleft/blobs, right: blobright/blobs, imu: pen/imu}
  - id: triangulator
    executable: fires-triangulator
    params: {calibration: config/calib/minoru.yaml, method: midpoint}
    inputs: {matches: matcher/matches}
  - id: identifier
    executable: fires-led-identifier
    inputs: {points: triangulator/points}
  - id: fuser
    executable: fires-kalman-fuser
    inputs: {vision: identifier/pose, imu: pen/imu}
  - id: smoother
    executable: fires-curve-smoother
    params: {window: 0.3}   # 15 Hz: a wider window for the same noise reduction
    inputs: {pose: fuser/pose, events: pen/events}

  # The surface half, as in config/sim-session.yaml: the ISS editor (docs/interaction.md: the pen's
  # buttons pick tools, confirm, undo, mark sharp), the reconstructor (V2) and the live view.
  - id: editor
    executable: fires-iss-editor
    params: {autosave: session/iss-session.json}
    inputs: {curves: smoother/curves, events: pen/events}
  - id: reconstructor
    executable: fires-reconstructor
    params: {method: v2, subdivision: cc-interp, steps: 2}
    inputs: {network: editor/network}
  - id: renderer
    executable: fires-renderer
    params: {headless: false, out_dir: session, fps: 15, trail: 60}   # --set renderer.headless=true without a display
    inputs: {points: triangulator/points, pose: fuser/pose, preview: smoother/preview, curves: smoother/curves,
             events: pen/events, diagnostics: editor/diagnostics, network: editor/network,
             surface: reconstructor/surface}
