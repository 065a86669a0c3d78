#!/usr/bin/env bash
# Pen stream decoder throughput on a recorded byte stream with ~1 % corrupted packets, against
# the link it decodes (230400 baud 8N1 = 23.04 KB/s). Records 100 simulated seconds from
# fires-pen-sim (accelerated 20×: 10 000 packets) through a real pty, then decodes the recording.
#   tools/bench/pen_parser/run.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/../../.."
build=${1:-build}
bin=$build/bin
tmp=$(mktemp -d)
trap 'kill "$sim_pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT
# ≈1 % of packets damaged: bit flips (0.7 %), duplicated bytes (0.2 %), 10 garbage bursts; 0.5 % dropped.
"$bin/fires-pen-sim" --link "$tmp/pen.tty" --log "$tmp/truth.jsonl" --time-scale 20 --init-time 0.1 --motion tour \
  --seed 11 --bit-flip-rate 4e-5 --dup-rate 1e-4 --bursts 10 --burst-every 900 --drop-rate 0.005 >/dev/null 2>"$tmp/sim.err" &
sim_pid=$!
for _ in $(seq 100); do [[ -e "$tmp/pen.tty" ]] && break; sleep 0.05; done
"$bin/fires-bench-pen-parser" record --device "$tmp/pen.tty" --seconds 5 --out "$tmp/stream.bin"
kill -TERM "$sim_pid"; wait "$sim_pid" || true
python3 - "$tmp/truth.jsonl" <<'PY'
import json, sys
s = [json.loads(l) for l in open(sys.argv[1]) if '"summary"' in l][0]["summary"]
n = s["imu_packets"] + s["button_packets"]
print(f"ground truth: {n} packets sent, {s['damaged']} damaged ({100*s['damaged']/n:.2f} %), {s['dropped']} dropped, "
      f"{s['bursts']} bursts")
PY
"$bin/fires-bench-pen-parser" parse --in "$tmp/stream.bin" --min-time 2 --json
