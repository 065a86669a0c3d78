# The "published" reconstruction benchmark: bench-reconstruction-published sends one network at a
# time to the reconstructor and times until its surface arrives. run-published.sh sets the method.
graph: bench-reconstruction-published
nodes:
  - id: bench
    executable: bench-reconstruction-published
    params: {out: /tmp/bench-reconstruction-published.md}
    inputs: {surface: recon/surface, diagnostics: recon/diagnostics}
  - id: recon
    executable: fires-reconstructor
    params: {subdivision: cc, steps: 2}
    inputs: {network: bench/network}
