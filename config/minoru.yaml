# A real Minoru stereo webcam (thesis §4, FIRES V2): two UVC devices, one fires-camera-capture
# per device, then a blob detector per camera. Check the device nodes with `v4l2-ctl
# --list-devices` and their controls with `v4l2-ctl -d /dev/video0 -l` (names are lower-cased
# with '_' here: auto_exposure, exposure_time_absolute, gain ...). The Minoru delivers YUYV or MJPG;
# the thesis streamed 15 Hz under Linux. Calibrate first: build/bin/calibrate --devices ... (see
# tools/calibrate/README.md).
#   build/bin/fires launch config/minoru.yaml --set cam_left.device=/dev/video2
graph: minoru
description: two V4L2 cameras (Minoru) + blob detectors

nodes:
  - id: cam_left
    executable: fires-camera-capture
    params:
      source: v4l2
      camera: left
      device: /dev/video0
      width: 640
      height: 480
      fps: 15
      pixel_format: auto      # GREY, YUYV or MJPG, whichever the device offers first
      buffers: 4
      controls: [auto_exposure=1, exposure_time_absolute=100]   # manual exposure, 10 ms (100 µs units)
    outputs: {frames: CameraFrame}

  - id: cam_right
    executable: fires-camera-capture
    params:
      source: v4l2
      camera: right
      device: /dev/video2
      width: 640
      height: 480
      fps: 15
      pixel_format: auto
      buffers: 4
      controls: [auto_exposure=1, exposure_time_absolute=100]
    outputs: {frames: CameraFrame}

  - id: blob_left
    executable: fires-blob-detector
    inputs:
      frames: {from: cam_left/frames, policy: keep_last, depth: 2}
    outputs: {blobs: BlobList}

  - id: blob_right
    executable: fires-blob-detector
    inputs:
      frames: {from: cam_right/frames, policy: keep_last, depth: 2}
    outputs: {blobs: BlobList}
