# Interactive surface sketching on the simulated tracking chain: config/sim-tracking.yaml's nodes
# (simulated smart pen + driver, two synthetic cameras, blob detection, matching, triangulation,
# LED identification, fusion, smoothing, recording) plus the ISS editor (nodes/iss_editor), which
# turns each smoothed curve into an edit of the curve network (docs/interaction.md), the
# reconstructor (its surface) and the renderer (headless PNGs; its commands go to the editor).
#   build/bin/fires launch config/sim-sketch.yaml                     # Ctrl-C to stop
#   build/bin/fires tap editor/network --once                         # the network (PolylineMesh)
#   build/bin/fires tap editor/diagnostics                            # what each stroke did
#   build/bin/fires tap reconstructor/surface --once                  # the surface (SurfaceMesh)
#   build/bin/fires launch config/sim-sketch.yaml --set editor.autosave=/tmp/s.json --set editor.session=/tmp/s.json
# The graph format has no include, so the tracking chain is repeated from sim-tracking.yaml (keep
# the two in step; the sketch session is meant to grow this file into the main job).
graph: sim-sketch
nodes:
  - id: pensim
    executable: fires-pen-sim
    params:
      link: /tmp/fires-sim-sketch-pen.tty
      motion: strokes
      rate_hz: 100
  - id: pen
    executable: fires-pen-driver
    params:
      device: /tmp/fires-sim-sketch-pen.tty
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

  - id: editor
    executable: fires-iss-editor
    params: {autosave: sim-sketch-session.json}
    inputs: {curves: smoother/curves, events: pen/events, commands: renderer/commands}

  # The surface of the network (nodes/reconstructor): rebuilt per network revision, always the
  # newest (older pending networks are dropped and counted).
  - id: reconstructor
    executable: fires-reconstructor
    params: {method: v2, subdivision: cc-interp, steps: 2}
    inputs: {network: editor/network}

  # The live view (nodes/renderer), headless here so the graph runs with no display: a PNG per
  # surface revision and final.png in sim-sketch-view/ (--set renderer.headless=false for a window).
  - id: renderer
    executable: fires-renderer
    params: {headless: true, out_dir: sim-sketch-view, fps: 10}
    inputs: {left_frames: camleft/frames, right_frames: camright/frames, left_blobs: blobleft/blobs,
             right_blobs: blobright/blobs, points: triangulator/points, pose: fuser/pose,
             preview: smoother/preview, curves: smoother/curves, truth: camleft/truth, events: pen/events,
             network: editor/network, surface: reconstructor/surface}
