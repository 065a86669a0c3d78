# Test graph: a burst of sphere networks (revisions 1..count, all at once) into the reconstructor,
# its surfaces and reports into a recorder.
graph: recon-burst
nodes:
  - id: src
    executable: fires-test-network-source
    params: {count: 12}
    outputs: {network: PolylineMesh}
  - id: recon
    executable: fires-reconstructor
    inputs: {network: src/network}
    outputs: {surface: SurfaceMesh, diagnostics: ReconstructionReport}
  - id: rec
    executable: fires-test-surface-recorder
    params: {out: /tmp/unused.json}
    inputs: {surface: recon/surface, diagnostics: recon/diagnostics}
