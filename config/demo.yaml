# The demo graph: a counter source -> a relay that transforms and forwards -> a sink that checks
# that every sequence number arrives, in order. `fires launch config/demo.yaml` runs it.
graph: demo
description: counter -> relay -> sink, checks zero loss end to end

nodes:
  - id: counter
    executable: fires-demo-counter
    params:
      rate_hz: 1000
      count: 5000
    outputs:
      out: Counter

  - id: relay
    executable: fires-demo-relay
    params:
      scale: 2
      offset: 1
    inputs:
      in: counter/out
    outputs:
      out: Counter

  - id: sink
    executable: fires-demo-sink
    params:
      expect_count: 5000
    inputs:
      in:
        from: relay/out
        policy: queue
        depth: 10000
        input_timeout: 2s
