# The simulated FIRES V1 rig: two Wiimote IR cameras (config/rigs/wiimote-sim.yaml) tracking the
# pen's LEDs on board and reporting up to 4 blobs each on a 1024×768 grid at 100 Hz (thesis §4),
# plus the simulated pen on the same motion and epoch. No blob detector: the cameras publish
# BlobList themselves.
#   build/bin/fires launch config/wiimote-sim.yaml
#   build/bin/fires tap wii_left/blobs
graph: wiimote-sim
description: pen simulator + two emulated Wiimote cameras

nodes:
  - id: pensim
    executable: fires-pen-sim
    params:
      link: /tmp/fires-wiimote-sim-pen.tty
      motion: figure-eight
      time_scale: 1.0
      rate_hz: 100
    outputs: {truth: GroundTruth}

  - id: driver
    executable: fires-pen-driver
    params:
      device: /tmp/fires-wiimote-sim-pen.tty
      wait_for_device: 10
    outputs: {imu: ImuSample, events: PenEvent, link: PenLinkStats}

  - id: wii_left
    executable: fires-camera-capture
    params:
      source: wiimote-sim
      rig: wiimote-sim
      camera: left
      motion: figure-eight
      time_scale: 1.0
    outputs: {blobs: BlobList, truth: GroundTruth}

  - id: wii_right
    executable: fires-camera-capture
    params:
      source: wiimote-sim
      rig: wiimote-sim
      camera: right
      motion: figure-eight
      time_scale: 1.0
    outputs: {blobs: BlobList, truth: GroundTruth}
