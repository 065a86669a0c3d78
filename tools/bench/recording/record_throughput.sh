#!/usr/bin/env bash
# Recording throughput of `fires record` against the disk's raw sequential write speed, measured
# in the same run (dd), as ratios.
#   tools/bench/recording/record_throughput.sh [--dir DIR] [--seconds S] [--rates "120 240 480"]
# 1. dd: raw sequential write (1 MiB blocks, fdatasync at the end) into DIR.
# 2. storage only (fires-bench-recording): 640x480 frames pushed as fast as the writer takes them.
# 3. end to end: fires launch tools/bench/recording/stereo-120hz.yaml --record (two 640x480 Gray8 cameras,
#    ZeroMQ, the recorder as a node) at the reference 120 Hz, then at higher rates; every message
#    must be stored or counted (stored + lost + overflow == published), and a rate counts as
#    sustained only with zero drops.
# Needs a Release build in build/ (tools/setup.sh) and python3 (for reading the JSON summaries).
set -euo pipefail
cd "$(dirname "$0")/../../.."
dir=${TMPDIR:-/tmp}/fires-bench-record
seconds=10
rates="120 240 480 960"
while (($#)); do
  case "$1" in
    --dir) dir=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --rates) rates=$2; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "record_throughput.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
bin=build/bin
for b in fires fires-bench-recording fires-bench-frame-source; do
  [[ -x $bin/$b ]] || { echo "record_throughput.sh: $bin/$b is missing; run tools/setup.sh first" >&2; exit 2; }
done
mkdir -p "$dir"
export FIRES_RUN_DIR="$dir/run"
json() { python3 -c "import json,sys; d=json.loads([l for l in sys.stdin.read().splitlines() if l.startswith('{')][-1]); print($1)"; }

echo "== disk: dd, 2 GiB sequential write into $dir (fdatasync at the end)" >&2
dd_out=$(dd if=/dev/zero of="$dir/dd.bin" bs=1M count=2048 conv=fdatasync 2>&1 | tail -1)
rm -f "$dir/dd.bin"
dd_mbps=$(python3 -c "import re,sys; s='$dd_out'; m=re.search(r'(\d+) bytes.*copied, ([\d.]+) s', s); print('%.1f' % (int(m.group(1))/float(m.group(2))/1e6))")
echo "   $dd_out" >&2

echo "== storage only: fires-bench-recording for $seconds s" >&2
st=$($bin/fires-bench-recording --dir "$dir" --seconds "$seconds")
echo "   $(echo "$st" | head -1)" >&2
st_mbps=$(echo "$st" | json 'd["MBps"]')
st_ck=$(echo "$st" | json 'd["MBps_with_checkpoint"]')
st_msgs=$(echo "$st" | json 'd["msgs_per_s"]')

rows=()
best=0
for r in $rates; do
  count=$(python3 -c "print(int($r*$seconds))")
  db="$dir/stereo-$r.db"
  rm -f "$db" "$db-wal" "$db-shm"
  echo "== end to end: 2 x 640x480 at $r Hz for $seconds s (offered $(python3 -c "print('%.0f' % (2*307296*$r/1e6))") MB/s)" >&2
  t0=$(date +%s.%N)
  $bin/fires launch tools/bench/recording/stereo-120hz.yaml --namespace "bench$r" --set left.rate_hz=$r --set right.rate_hz=$r \
    --set left.count=$count --set right.count=$count --record "$db" > "$dir/launch-$r.log" 2>&1 || {
      echo "   the launch failed; see $dir/launch-$r.log" >&2; continue; }
  t1=$(date +%s.%N)
  info=$($bin/fires info "$db" --json)
  line=$(echo "$info" | json '"%d %d %.1f %d %d %d %s" % (
    sum(t["messages"] for t in d["topics"] if t["topic"].endswith("/frame")),
    sum(t["bytes"] for t in d["topics"] if t["topic"].endswith("/frame")),
    max(t["last_receive_ns"] for t in d["topics"] if t["topic"].endswith("/frame")) / 1e9 -
    min(t["first_receive_ns"] for t in d["topics"] if t["topic"].endswith("/frame")) / 1e9,
    sum(t["lost"] + t["overflow"] for t in d["topics"] if t["topic"].endswith("/frame")),
    sum((t["published"] or 0) for t in d["topics"] if t["topic"].endswith("/frame")),
    sum(t["rejected"] for t in d["topics"] if t["topic"].endswith("/frame")),
    "yes" if d["closed_cleanly"] else "no")')
  read -r msgs bytes span drops published rejected clean <<<"$line"
  wall=$(python3 -c "print('%.2f' % ($t1-$t0))")
  mbps=$(python3 -c "print('%.1f' % ($bytes/1e6/$span))")
  mps=$(python3 -c "print('%.0f' % ($msgs/$span))")
  accounted=$([[ $((msgs + drops)) -eq $published ]] && echo yes || echo NO)
  rows+=("$(printf '%6s Hz %9s %9s %8s %8s %7s %10s %10s %6s' "$r" "$msgs" "$published" "$drops" "$mbps" "$mps" "$accounted" "$wall" "$clean")")
  if [[ $drops -eq 0 && $accounted == yes ]]; then best=$mbps; fi
  rm -f "$db" "$db-wal" "$db-shm"
done

echo
echo "Recording throughput (disk: $dir)"
printf '  %-44s %10s %8s\n' "measurement" "MB/s" "vs dd"
ratio() { python3 -c "print('%.2f' % ($1/$dd_mbps))"; }
printf '  %-44s %10s %8s\n' "dd raw sequential write (fdatasync)" "$dd_mbps" "1.00"
printf '  %-44s %10s %8s\n' "storage only, ingest ($st_msgs msgs/s)" "$st_mbps" "$(ratio "$st_mbps")"
printf '  %-44s %10s %8s\n' "storage only, incl. final WAL checkpoint" "$st_ck" "$(ratio "$st_ck")"
printf '  %-44s %10s %8s\n' "end to end, highest rate with zero drops" "$best" "$(ratio "$best")"
echo
echo "End to end (fires launch --record), two 640x480 Gray8 streams:"
printf '  %9s %9s %9s %8s %8s %7s %10s %10s %6s\n' "rate" "stored" "published" "dropped" "MB/s" "msgs/s" "accounted" "wall_s" "clean"
for row in "${rows[@]}"; do echo "  $row"; done
echo "  (accounted: stored + lost + overflow == the publishers' own counts; WAL mode writes every byte twice,"
echo "   so once the page cache is full the sustained rate tends to about half the dd speed)"
