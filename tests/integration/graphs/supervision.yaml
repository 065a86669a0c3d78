# A relay that exits with code 1 after 40 messages: restarted with growing delays (0.2, 0.4,
# then capped at 0.5 s), given up after 3 restarts; not critical, so the rest keeps running.
graph: supervision
nodes:
  - id: counter
    executable: fires-demo-counter
    params: {rate_hz: 200}
    outputs: {out: Counter}
  - id: relay
    executable: fires-demo-relay
    params: {fail_after: 40}
    restart_policy: on-failure
    max_restarts: 3
    restart_delay: 0.2
    restart_delay_max: 0.5
    critical: false
    inputs: {in: counter/out}
    outputs: {out: Counter}
  - id: sink
    executable: fires-demo-sink
    inputs: {in: relay/out}
