# A relay that stops responding after 40 messages: the health check kills it after 1 s of
# silence and restarts it once, then gives up; the rest keeps running.
graph: hang
nodes:
  - id: counter
    executable: fires-demo-counter
    params: {rate_hz: 200}
    outputs: {out: Counter}
  - id: relay
    executable: fires-demo-relay
    params: {hang_after: 40}
    health_check_timeout: 1.0
    max_restarts: 1
    restart_delay: 0.1
    critical: false
    inputs: {in: counter/out}
    outputs: {out: Counter}
  - id: sink
    executable: fires-demo-sink
    inputs: {in: relay/out}
