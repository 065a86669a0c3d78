# The main job on the Wiimote pair of FIRES V1 (thesis §4, §7.1–7.2): two Wiimotes tracking the
# pen's IR LEDs on board (≤ 4 blobs each, 1024×768 report grid, 100 Hz, through libxwiimote: the
# camera-capture `wiimote` source publishes BlobList directly, no blob detectors), the smart pen over
# Bluetooth SPP (/dev/rfcomm0), and the ISS editor, reconstructor and renderer of
# config/sim-session.yaml. Pair both Wiimotes (hid-wiimote; `xwiishow list` prints their sysfs
# paths: set camleft/camright's wiimote_device), calibrate the pair (tools/calibrate) into
# config/calib/wiimote.yaml, then
#   build/bin/fires validate config/wiimote-session.yaml
#   build/bin/fires launch config/wiimote-session.yaml --record session/recording.db   # Ctrl-C ends it
graph: wiimote-session
nodes:
  - id: pen
    executable: fires-pen-driver
    params:
      device: /dev/rfcomm0
      wait_for_device: 30
    outputs: {imu: ImuSample, events: PenEvent}

  - id: camleft
    executable: fires-camera-capture
    params: {source: wiimote, rig: wiimote-sim, camera: left, wiimote_device: ""}   # xwiishow list: set both
    outputs: {blobs: BlobList}
  - id: camright
    executable: fires-camera-capture
    params: {source: wiimote, rig: wiimote-sim, camera: right, wiimote_device: ""}
    outputs: {blobs: BlobList}

  - id: matcher
    executable: fires-stereo-matcher
    # Wiimote centroids are coarse (σ ≈ 1 report px): a wider epipolar gate.
    params: {calibration: config/calib/wiimote.yaml, max_epipolar_px: 6.0, sigma_floor_px: 0.5}
    inputs: {left: camleft/blobs, right: camright/blobs, imu: pen/imu}
  - id: triangulator
    executable: fires-triangulator
    params: {calibration: config/calib/wiimote.yaml, method: midpoint, max_reprojection_px: 8.0}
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
