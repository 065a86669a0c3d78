# The renderer's command panel driving the ISS editor (tests/render/test_renderer_editor.cpp): a
# curve source draws a square boundary and a chord; the renderer, headless, clicks through its own
# panel by script (Hole, Insert, a click on a network curve, Apply sharpness, Undo twice) and shows
# the editor's network and diagnostics; the editor acts on each Command.
graph: renderer-editor
# The test stops the graph with SIGINT and then reads final.json, which the renderer writes after
# the stop (a last frame drawn, read back, PNG-encoded and fsynced): 0.06 s idle in Release, 0.5 s
# under ASan at load 8, more at load 16+, while the default stop_timeout (1.5 s) kills a node still
# writing and the launch still exits 0. 30 s: the test judges the final frame, not how fast it is.
stop_timeout: 30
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
