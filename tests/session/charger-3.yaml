# The first strokes of config/sessions/charger.yaml (keep the object and hand in step with it), the
# middle front-to-back curve marked sharp so the mark_sharp press is exercised: tests/session.
session: charger-3
description: the charger session shortened for the integration test — the boundary and the two middle curves, one marked sharp
seed: 17
stroke_budget: 3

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
    during: [mark_sharp]
