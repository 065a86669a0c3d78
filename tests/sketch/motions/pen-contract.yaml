# The interaction contract played by a scripted pen (tests/sketch/test_pen_contract.cpp; buttons per
# docs/interaction.md §3, default button_actions; long_press 0.5 s). Mode-button masks: 1 = stroke
# (button 0), 2 = button 1 (next tool / long: previous), 4 = button 2 (confirm / long: navigate /
# while drawing: mark sharp), 8 = button 3 (cancel or undo / long: redo). Metres, world frame.
start: {tip: [0, 0, 0.6], axis: [0.2, -0.9, -0.4], roll: 0}
transit: 0.4
segments:
  - hold: 2.5                          # power-on: the pen streams after about 1.2 s
  # Every tool once with short presses of button 1: Insert, Hole, Glue, Skin, Mirror, Align,
  # Delete, Sharpness, Select, Navigate.
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.8}}   # long: previous tool (Select)
  - hold: 1.0
  - {click: {buttons: 4, hold: 0.8}}   # long: tool:navigate
  - hold: 1.0
  - {click: {buttons: 2, hold: 0.08}}  # next of Navigate wraps to Insert
  - hold: 0.22
  # Two disks: circles of 6 cm radius facing the camera at 0.60 and 0.75 m.
  - circle: {center: [0, 0, 0.6], radius: 0.06, normal: [0, 0, 1], period: 2.0, turns: 1, ease: true, draw: true}
  - hold: 0.3
  - circle: {center: [0, 0, 0.75], radius: 0.06, normal: [0, 0, 1], period: 2.0, turns: 1, ease: true, draw: true}
  - hold: 0.3
  # Glue (Insert -> Hole -> Glue): C1 from one border to the other, a confirm too early (the editor
  # says what is missing), C2, then the halves picked by pointing: a tap (a 7 mm stroke, shorter
  # than the editor's tap_length) near the upper piece of each border.
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - {click: {buttons: 2, hold: 0.08}}
  - hold: 0.22
  - polyline: {points: [[0.06, 0, 0.6], [0.06, 0, 0.75]], speed: 0.15, draw: true}
  - hold: 0.2
  - {click: {buttons: 4, hold: 0.08}}
  - hold: 0.22
  - polyline: {points: [[-0.06, 0, 0.6], [-0.06, 0, 0.75]], speed: 0.15, draw: true}
  - hold: 0.2
  - polyline: {points: [[-0.0035, 0.062, 0.6], [0.0035, 0.062, 0.6]], speed: 0.025, draw: true}
  - hold: 0.2
  - polyline: {points: [[-0.0035, 0.063, 0.75], [0.0035, 0.063, 0.75]], speed: 0.025, draw: true}
  - hold: 0.4
  # Undo the glue (button 3 short: nothing collected, so undo), redo it (long), undo it again.
  - {click: {buttons: 8, hold: 0.08}}
  - hold: 0.4
  - {click: {buttons: 8, hold: 0.8}}
  - hold: 1.0
  - {click: {buttons: 8, hold: 0.08}}
  - hold: 0.4
  # Back to Insert with two long presses of button 1 (Glue -> Hole -> Insert), then a chord across
  # the first disk marked sharp by button 2 while drawing.
  - {click: {buttons: 2, hold: 0.8}}
  - hold: 1.0
  - {click: {buttons: 2, hold: 0.8}}
  - hold: 1.0
  - line: {to: [0, -0.06, 0.6], duration: 0.5}
  - buttons: 1
  - line: {to: [0, 0, 0.6], duration: 0.6}
  - {click: {buttons: 4, hold: 0.08}}
  - line: {to: [0, 0.06, 0.6], duration: 0.6}
  - buttons: 0
  - hold: 1.5
