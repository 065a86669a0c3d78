# The renderer's command panel driving the ISS editor (tests/render/test_renderer_editor.cpp): a
# curve source draws a square boundary and a chord; the renderer, headless, clicks through its own
# panel by script (Hole, Insert, a click on a network curve, Apply sharpness, Undo twice) and shows
# the editor's network and diagnostics; the editor acts on each Command.
graph: renderer-editor
nodes:
  - id: source
    executable: fires-test-scene-source
  - id: editor
    executable: fires-iss-editor
    params: {autosave: ""}
    inputs: {curves: source/curves, commands: renderer/commands}
  - id: renderer
    executable: fires-renderer
    params:
      fps: 20
      width: 640
      height: 480
      script: [wait_network:2, "click:Hole", "click:Insert", click_network:0, "click:Apply sharpness",
               wait_network:3, "click:Undo", wait_network:4, "click:Undo", wait_network:5]
    inputs: {network: editor/network, diagnostics: editor/diagnostics}
