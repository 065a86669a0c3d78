# A person sketching in front of the simulated cameras (tests/sketch/test_sim_sketch.cpp, played by
# config/sim-sketch.yaml's pen simulator and both synthetic cameras): a square boundary (8 cm, at
# 0.5 m, drawn with a stop at each corner), then two chords that cross: the editor's network goes
# (V, E, F) = (4, 4, 1), (6, 7, 2), (9, 12, 4). Metres, world (left camera) frame.
start: {tip: [0, 0, 0.5], axis: [0.2, -0.9, -0.4], roll: 0}
segments:
  - hold: 2.5                          # power-on: the pen streams after about 1.2 s
  - polyline: {points: [[-0.04, -0.04, 0.5], [0.04, -0.04, 0.5], [0.04, 0.04, 0.5], [-0.04, 0.04, 0.5],
                        [-0.04, -0.04, 0.5]], speed: 0.1, draw: true}
  - hold: 0.5
  - polyline: {points: [[-0.04, 0, 0.5], [0.04, 0, 0.5]], speed: 0.1, draw: true}
  - hold: 0.5
  - polyline: {points: [[0, -0.04, 0.5], [0, 0.04, 0.5]], speed: 0.1, draw: true}
  - hold: 1.5
