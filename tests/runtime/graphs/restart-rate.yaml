# The restart limit is a rate (tests/runtime/test_restart_rate.cpp): the relay exits with code 1
# after 40 messages (0.2 s at 200 Hz), and is allowed one restart within any 0.4 s. Its faults are
# at least 0.5 s apart (0.3 s delay + start + 0.2 s), so it is restarted again and again; the test
# also runs it with a 30 s window, where the second fault is one too many.
graph: restart-rate
nodes:
  - id: counter
    executable: fires-demo-counter
    params: {rate_hz: 200}
    outputs: {out: Counter}
  - id: relay
    executable: fires-demo-relay
    params: {fail_after: 40}
    max_restarts: 1
    restart_window: 0.4
    restart_delay: 0.3
    restart_delay_max: 0.3
    critical: false
    inputs: {in: counter/out}
    outputs: {out: Counter}
  - id: sink
    executable: fires-demo-sink
    inputs: {in: relay/out}
