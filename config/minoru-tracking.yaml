# The tracking chain on the real hardware of FIRES V2 (thesis §4): a Minoru stereo webcam (two
# V4L2 devices, 640×480; the thesis streamed 15 Hz under Linux) and the smart pen over Bluetooth
# SPP (/dev/rfcomm0, see nodes/pen_driver/README.md). Calibrate first (thesis §4.1.1, Zhang):
#   build/bin/calibrate ... -o config/calib/minoru.yaml        (tools/calibrate, OpenCV YAML)
#   build/bin/fires validate config/minoru-tracking.yaml
#   build/bin/fires launch config/minoru-tracking.yaml          # from the repository root
# The calibration path is relative to the directory the launcher runs in. The IR-pass filters
# and a fixed short exposure make the LEDs the only bright spots; set the device controls below
# for your cameras (v4l2-ctl -d /dev/video0 -l).
graph: minoru-tracking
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
  - id: recorder
    executable: fires-curve-recorder
    params: {path: curves.jsonl}
    inputs: {curves: smoother/curves, strokes: smoother/strokes}
