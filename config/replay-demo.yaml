# The demo graph fed by a recording instead of its live counter: the relay and the sink cannot
# tell the difference (same topic, type, origin, greeting and timing; docs/architecture.md §2, §4).
#   fires launch config/demo.yaml --record /tmp/fires-demo.db     # 1. record a session
#   fires launch config/replay-demo.yaml                           # 2. replay it
# (the same as: fires launch config/demo.yaml --replace counter=replay:/tmp/fires-demo.db)
graph: replay-demo
description: recorded counter -> live relay -> live sink

nodes:
  - id: counter
    executable: fires
    # fires replay FILE.db --node NODE [--rate R] [--loop] [--start S] [--end S] [--topics ...]
    # The recording's path is taken relative to the working directory of fires launch.
    args: [replay, /tmp/fires-demo.db, --node, counter]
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
