# Interference in view of the `circle` motion for the pipeline test: a reflective table just
# below the pen mirrors LED 1, and a lamp stands behind the work area.
reflections:
  - {point: [0, 0.07, 0], normal: [0, -1, 0], reflectivity: 0.4, leds: [1]}
lamps:
  - {position: [0.25, -0.15, 1.4], flux_dn: 4000, size_scale: 1.5}
