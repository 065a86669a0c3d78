# Interference for the synthetic rig (fires-camera-capture param `scene`): a reflective table
# below the pen mirrors the two LEDs nearest the tip, a lamp stands behind the work area, and a
# small sphere (a knuckle) can hide LEDs from one camera. Coordinates: world = left camera
# (x right, y down, z forward), metres. Every key is optional; see
# nodes/camera_capture/lib/fires/vision/synthetic_scene.hpp.
description: reflective table, a lamp, a knuckle
pen: {tip_led_offset: 0.0, d1: 0.070, d2: 0.040, d3: 0.050}
led_emission: {axis_pen: [0, 0, 0], half_angle_deg: 90}    # [0,0,0]: the LEDs shine in every direction
reflections:
  - {point: [0, 0.12, 0], normal: [0, -1, 0], reflectivity: 0.3, leds: [1, 2]}
lamps:
  - {position: [0.25, -0.15, 1.4], flux_dn: 4000, size_scale: 1.5}
occluders:
  - {centre: [0.10, 0.02, 0.35], radius: 0.015}
