# The battery charger of thesis Fig. 7.2, as a drawing session (docs/sessions.md): a rounded box
# lying on the table 0.6 m in front of the left camera, acquired from above (the thesis drew half
# the object): the part above its vertical walls. First the boundary (the rounded rectangle where
# the walls end; docs/sessions.md says why not at mid height), then curve insertions across the
# top from border to border; the two curves along the long edges of the flat top face are marked
# sharp (mark_sharp while drawing), so the subdivision keeps that face flat instead of bulging it.
# (Marking all four outline curves sharp makes the corner patches worse: true-curve p95 2.5 mm
# instead of 1.3 mm, sketch/tests.)
# World frame = the left camera's: x right, y down, z forward, metres. Waypoints are in the object
# frame (relative to object.center) and are projected onto the surface.
session: charger
description: rounded box (Fig. 7.2), its top — a boundary, then six curve insertions, two marked sharp
seed: 17
stroke_budget: 7          # fixed: the session never adds strokes to reach an accuracy figure

object:                   # ground truth: points 15 mm from the inner box; 150 × 60 × 90 mm overall
  shape: rounded_box
  center: [0.0, 0.06, 0.6]
  half_extents: [0.060, 0.015, 0.030]
  radius: 0.015
  enclosed_normal: [0, -1, 0]   # −y is up
  enclosed_offset: 0.015        # the part above the walls: the rounded top (the boundary is drawn there)

hand:
  axis: [0.0, -0.85, -0.5]      # pen tilted up and toward the cameras (LEDs in view)
  wobble: 0.05                  # rad, slow
  tremor_rms: 0.0002            # m RMS, physiological tremor
  tremor_hz: [8, 12]
  end_offset: [0.001, 0.003]    # stroke ends this far off the aimed point, m
  speed: 0.12                   # m/s mean along a stroke
  lift: 0.03                    # retreat/approach distance, m
  dwell: 0.15
  hover: 0.3

start_tip: [0.0, -0.04, 0.55]
lead_in: 3.0           # s before the first approach: the pen simulator starts and the driver connects
lead_out: 1.5

strokes:
  - name: boundary
    closed: true
    through: [[0, -0.015, -0.045], [0.075, -0.015, -0.045], [0.075, -0.015, 0.045], [-0.075, -0.015, 0.045], [-0.075, -0.015, -0.045]]
  - name: middle, left to right
    through: [[-0.075, -0.015, 0], [-0.075, -0.03, 0], [0.075, -0.03, 0], [0.075, -0.015, 0]]
  - name: middle, front to back
    through: [[0, -0.015, -0.045], [0, -0.03, -0.045], [0, -0.03, 0.045], [0, -0.015, 0.045]]
  - name: top face left edge
    through: [[-0.060, -0.015, -0.045], [-0.060, -0.03, -0.045], [-0.060, -0.03, 0.045], [-0.060, -0.015, 0.045]]
  - name: top face right edge
    through: [[0.060, -0.015, -0.045], [0.060, -0.03, -0.045], [0.060, -0.03, 0.045], [0.060, -0.015, 0.045]]
  - name: top face front edge
    through: [[-0.075, -0.015, -0.030], [-0.075, -0.03, -0.030], [0.075, -0.03, -0.030], [0.075, -0.015, -0.030]]
    during: [mark_sharp]
  - name: top face back edge
    through: [[-0.075, -0.015, 0.030], [-0.075, -0.03, 0.030], [0.075, -0.03, 0.030], [0.075, -0.015, 0.030]]
    during: [mark_sharp]
