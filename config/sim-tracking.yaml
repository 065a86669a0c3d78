# The whole 3D tracking chain on the simulated Minoru rig (thesis Fig. 4.1; docs/architecture.md §2): the
# simulated smart pen (firmware on a pty + driver) and two synthetic cameras play the same
# scripted motion — the pen drawing strokes with the draw button held — and the chain turns the
# images into smoothed 3D curves, recorded to curves.jsonl.
#   build/bin/fires launch config/sim-tracking.yaml                 # Ctrl-C to stop
#   build/bin/fires tap smoother/preview                            # the stroke being drawn
#   build/bin/fires tap smoother/curves --once                      # a finished curve
#   build/bin/fires launch config/sim-tracking.yaml --set camleft.motion=M.yaml --set camright.motion=M.yaml \
#       --set pensim.motion=M.yaml --set recorder.path=/tmp/curves.jsonl
# The motion must be the same in pensim, camleft and camright (they share the graph's start epoch).
graph: sim-tracking
nodes:
  - id: pensim
    executable: fires-pen-sim
    params:
      link: /tmp/fires-sim-tracking-pen.tty
      motion: strokes
      rate_hz: 100
  - id: pen
    executable: fires-pen-driver
    params:
      device: /tmp/fires-sim-tracking-pen.tty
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
