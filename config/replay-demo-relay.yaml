# A recording standing in for a node in the middle of a pipeline: the relay's recorded output
# replayed at twice the original speed feeds the sink; no counter is needed. Record first:
#   fires launch config/demo.yaml --record /tmp/fires-demo.db
#   fires launch config/replay-demo-relay.yaml
#   fires tap relay/out --hz --latency         # from another terminal, while it runs
graph: replay-demo-relay
description: recorded relay output at 2x speed -> live sink

nodes:
  - id: relay
    executable: fires
    args: [replay, /tmp/fires-demo.db, --node, relay, --rate, "2"]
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
