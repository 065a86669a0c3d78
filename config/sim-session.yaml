# The main job: FIRES on the simulated pen — pen strokes in, a surface out (thesis §3.2 Fig. 3.1 b,
# §7.2). The simulated smart pen plays a drawing session (config/sessions/*.yaml, docs/sessions.md:
# strokes on a known object, held as a person holds a pen) before the simulated Minoru rig; the
# tracking chain (blobs → matching → triangulation → LED identification → fusion with the IMU →
# smoothing) turns each stroke into a curve, the ISS editor (docs/interaction.md) into an edit of the
# curve network, the reconstructor (V2) into the surface, and the renderer draws it (headless PNGs).
# `build/bin/fires sketch` (graph/cli/cmd_sketch.cpp) launches this graph with a session, records
# the blob, IMU and pen-event streams, and writes session/ with its report; run by hand:
#   build/bin/fires launch config/sim-session.yaml --set pensim.motion=config/sessions/charger.yaml \
#     --set camleft.motion=config/sessions/charger.yaml --set camright.motion=config/sessions/charger.yaml \
#     --set pensim.duration=40 --set camleft.frames=1200 --set camright.frames=1200
# It ends by itself: the pen simulator stops after `duration`, the cameras after `frames`; the pen
# driver then ends its stream (end_on_loss), every node drains its inputs, the reconstructor rebuilds
# the last network and the renderer writes final.png. The renderer's `commands` output (its window
# panel) is not wired to the editor here: that edge would close a loop (editor → renderer → editor)
# in which neither node's inputs ever end.
graph: sim-session
nodes:
  - id: pensim
    executable: fires-pen-sim
    params:
      link: /tmp/fires-sim-session-pen.tty
      motion: config/sessions/charger.yaml
      rate_hz: 100
      duration: 40
      init_time: 0.2     # s: the pen is connected well before the session's first stroke (lead_in)
  - id: pen
    executable: fires-pen-driver
    params:
      device: /tmp/fires-sim-session-pen.tty
      wait_for_device: 10
      give_up_after: 1
      end_on_loss: true
      # button_actions: the driver's default, docs/interaction.md §3 (the session's presses use it)
    outputs: {imu: ImuSample, events: PenEvent}

  - id: camleft
    executable: fires-camera-capture
    params: {source: synthetic, rig: minoru-sim, camera: left, motion: config/sessions/charger.yaml, frames: 1200}
    outputs: {frames: CameraFrame, truth: GroundTruth}
  - id: camright
    executable: fires-camera-capture
    params: {source: synthetic, rig: minoru-sim, camera: right, motion: config/sessions/charger.yaml, frames: 1200}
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
  - id: editor
    executable: fires-iss-editor
    params: {autosave: session/iss-session.json}
    inputs: {curves: smoother/curves, events: pen/events}

  # The surface of the network (nodes/reconstructor): rebuilt per network revision, always the
  # newest (older pending networks are dropped and counted).
  - id: reconstructor
    executable: fires-reconstructor
    params: {method: v2, subdivision: cc-interp, steps: 2}
    inputs: {network: editor/network}

  # The live view (nodes/renderer), headless so the graph runs with no display: a PNG per surface
  # revision and final.png in session/ (fires sketch opens a window when $DISPLAY is set). The camera
  # pictures are left out (their picture-in-picture would hide the object; `fires launch
  # config/sim-tracking-view.yaml` shows them).
  - id: renderer
    executable: fires-renderer
    params: {headless: true, out_dir: session, fps: 10, trail: 60}
    inputs: {points: triangulator/points, pose: fuser/pose, preview: smoother/preview, curves: smoother/curves,
             truth: camleft/truth, events: pen/events, diagnostics: editor/diagnostics, network: editor/network,
             surface: reconstructor/surface}
