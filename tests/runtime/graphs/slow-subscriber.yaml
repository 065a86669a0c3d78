# A fast source and a deliberately slow subscriber (tests/runtime/test_end_of_stream.cpp): the
# counter emits 1000 messages of 4 KiB in 0.5 s and finishes; the sink sleeps 5 ms per message,
# so it is about 4.5 s behind when the source is done. The tests vary the queues and the drain
# timeout with --set-free copies of this file (they write their own variants).
graph: slow-subscriber
nodes:
  - id: counter
    executable: fires-demo-counter
    params: {rate_hz: 2000, count: 1000, payload_bytes: 4096}
    outputs: {out: Counter}
  - id: slow
    executable: fires-test-slow-sink
    params: {delay_s: 0.005}
    inputs: {in: counter/out}
