# The simulated acquisition front end (docs/architecture.md §2): the simulated smart pen (firmware + IMU on a
# pty, read by the pen driver) and the synthetic Minoru rig render ONE scripted pen motion on the
# launch's common epoch (graph start) — images and IMU describe the same movement — then a blob
# detector per camera.
#   build/bin/fires launch config/sim-cameras.yaml
#   build/bin/fires tap blob_left/blobs          # BlobList: sub-pixel centroids, covariance
#   build/bin/fires tap cam_left/truth           # GroundTruth: pen pose, LEDs, ideal pixels
#   build/bin/fires launch config/sim-cameras.yaml --set cam_left.fps=120 --set cam_right.fps=120
#   build/bin/fires launch config/sim-cameras.yaml --set cam_left.scene=config/scenes/interference.yaml \
#                                                  --set cam_right.scene=config/scenes/interference.yaml
# The motion and time scale must be the same in pensim, cam_left and cam_right.
graph: sim-cameras
description: pen simulator + synthetic minoru-sim stereo rig + blob detectors

nodes:
  - id: pensim
    executable: fires-pen-sim
    params:
      link: /tmp/fires-sim-cameras-pen.tty
      motion: figure-eight
      time_scale: 1.0
      rate_hz: 100
    outputs: {truth: GroundTruth}

  - id: driver
    executable: fires-pen-driver
    params:
      device: /tmp/fires-sim-cameras-pen.tty
      wait_for_device: 10
    outputs: {imu: ImuSample, events: PenEvent, link: PenLinkStats}

  - id: cam_left
    executable: fires-camera-capture
    params:
      source: synthetic
      rig: minoru-sim          # config/rigs/minoru-sim.yaml
      camera: left
      motion: figure-eight
      time_scale: 1.0
    outputs: {frames: CameraFrame, truth: GroundTruth}

  - id: cam_right
    executable: fires-camera-capture
    params:
      source: synthetic
      rig: minoru-sim
      camera: right            # exposes 0.3 frame after the left camera (the rig's offset)
      motion: figure-eight
      time_scale: 1.0
    outputs: {frames: CameraFrame, truth: GroundTruth}

  - id: blob_left
    executable: fires-blob-detector
    params:
      electrons_per_dn: 10     # the rig's sensor gain, for the shot-noise part of the covariance
    inputs:
      frames: {from: cam_left/frames, policy: keep_last, depth: 2}
    outputs: {blobs: BlobList}

  - id: blob_right
    executable: fires-blob-detector
    params:
      electrons_per_dn: 10
    inputs:
      frames: {from: cam_right/frames, policy: keep_last, depth: 2}
    outputs: {blobs: BlobList}
