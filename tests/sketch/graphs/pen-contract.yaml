# The interaction contract with a scripted pen (tests/sketch/test_pen_contract.cpp): the real pen
# simulator plays a motion file with its button presses over its pty, the real pen driver turns the
# button packets into PenEvents (docs/interaction.md §3), the real curve smoother brackets the
# strokes, and the real ISS editor applies them. The poses come from fires-test-pose-player (the
# true pose of the same motion) instead of the camera chain; the observer records the editor's output.
graph: pen-contract
nodes:
  - id: pensim
    executable: fires-pen-sim
    params: {link: /tmp/fires-pen-contract.tty, motion: tests/sketch/motions/pen-contract.yaml, rate_hz: 100}
  - id: pen
    executable: fires-pen-driver
    params: {device: /tmp/fires-pen-contract.tty, wait_for_device: 10}
    outputs: {imu: ImuSample, events: PenEvent}
  - id: poses
    executable: fires-test-pose-player
    params: {motion: tests/sketch/motions/pen-contract.yaml}
  - id: smoother
    executable: fires-curve-smoother
    params: {preview: false}
    inputs: {pose: poses/pose, events: pen/events}
  - id: editor
    executable: fires-iss-editor
    params: {autosave: ""}
    inputs: {curves: smoother/curves, events: pen/events}
  - id: observer
    executable: fires-test-sketch-observer
    inputs: {network: editor/network, diagnostics: editor/diagnostics, events: pen/events, curves: smoother/curves}
