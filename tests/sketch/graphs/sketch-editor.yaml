# The iss_editor fed by a scripted stroke player (tests/sketch/test_sketch_editor.cpp).
graph: sketch-editor
nodes:
  - id: player
    executable: fires-test-stroke-player
    inputs: {network: editor/network, diagnostics: editor/diagnostics}
  - id: editor
    executable: fires-iss-editor
    params: {autosave: ""}
    inputs: {curves: player/curves, commands: player/commands}
