# The recording test load: the demo chain at 500 Hz plus a 300 KB/message stream at 100 Hz
# (a 640x480 8-bit frame is 307200 bytes), each checked for completeness by a sink.
graph: record-demo
nodes:
  - id: counter
    executable: fires-demo-counter
    params: {rate_hz: 500, count: 5000}
    outputs: {out: Counter}
  - id: relay
    executable: fires-demo-relay
    params: {scale: 3, offset: 7}
    inputs: {in: counter/out}
    outputs: {out: Counter}
  - id: sink
    executable: fires-demo-sink
    params: {expect_count: 5000}
    inputs:
      in: {from: relay/out, policy: queue, depth: 10000}
  - id: frames
    executable: fires-demo-counter
    params: {rate_hz: 100, count: 1000, payload_bytes: 307200}
    outputs: {out: Counter}
  - id: framesink
    executable: fires-demo-sink
    params: {expect_count: 1000}
    inputs:
      in: {from: frames/out, policy: queue, depth: 1000}
  # An unrelated live source: in a replay run its own timing error shows how much scheduling
  # noise the machine adds to any node at the same time (the control of the timing test).
  - id: metronome
    executable: fires-demo-counter
    params: {rate_hz: 500, count: 5000}
    outputs: {out: Counter}
