# The simulated smart pen and its driver: fires-pen-sim emulates the pen's firmware (thesis
# App. B) on a pseudo-terminal at `link`; fires-pen-driver opens that tty like /dev/rfcomm0,
# sends BT_START and publishes the decoded IMU stream.
#   build/bin/fires launch config/pen-sim.yaml
#   build/bin/fires tap driver/imu            # decoded samples (raw counts, SI, device time, pitch/roll)
#   build/bin/fires tap driver/link           # link health: rate, checksum errors, lost packets ...
#   build/bin/fires tap pensim/truth          # the simulator's ground truth for every packet
# For a real pen replace the pensim node by nothing and set driver.device (see nodes/pen_driver/README.md).
graph: pen-sim
nodes:
  - id: pensim
    executable: fires-pen-sim
    params:
      link: /tmp/fires-pen-sim.tty
      motion: figure-eight
      rate_hz: 100
    outputs: {truth: GroundTruth}
  - id: driver
    executable: fires-pen-driver
    params:
      device: /tmp/fires-pen-sim.tty
      wait_for_device: 10
    outputs: {imu: ImuSample, events: PenEvent, link: PenLinkStats}
