# Reference load of the recording benchmark: a 640x480 8-bit stereo pair at 120 Hz
# (2 x 307 KB x 120 Hz = 74 MB/s). tools/bench/recording/record_throughput.sh records it with --record
# and raises rate_hz to find the highest rate recorded with zero drops.
graph: stereo-bench
stats_interval: 1.0
nodes:
  - id: left
    executable: fires-bench-frame-source
    params: {rate_hz: 120, count: 1200, camera_id: left}
    outputs:
      frame: {type: CameraFrame, hwm: 2000}
  - id: right
    executable: fires-bench-frame-source
    params: {rate_hz: 120, count: 1200, camera_id: right}
    outputs:
      frame: {type: CameraFrame, hwm: 2000}
