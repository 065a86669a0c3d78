#!/usr/bin/env bash
# Smoothing benchmark: NL-SDF (`meshproc smooth IN OUT --method nlsdf`, no other flag) against
# MeshLab's "TwoStep Smooth" and "Taubin Smooth" (default parameters) on the same noisy meshes.
#   tools/bench/smoothing/smoothing_bench.sh [--meshes DIR] [--out DIR] [--set LIST] [--seeds LIST]
#                                            [--repeat N] [--nlsdf-args ARGS]
# --set: comma-separated FILE:C pairs, noise c1 = c2 = C by eq. 2.36 (default
#   "fandisk.off:-0.6,igea.ply:0.8,bumpy-cube.obj:0.4"); --seeds: noise seeds (default "1 2 3");
# --repeat: timing runs per method, best kept (default 3); --nlsdf-args: extra meshproc flags
#   (default none: the benchmark is of meshproc's defaults). Installs meshlab and xvfb with
#   apt-get when they are missing (docs/architecture.md §8).
# Prints per mesh and seed the normal error, distances, volume change and whole-process wall and
# CPU time (user + sys of the process tree: file read + smoothing + file write; MeshLab's includes
# xvfb-run and its start-up, shown by a load+save row without a filter), then the ratios: NL-SDF
# normal error / each peer's and NL-SDF CPU / TwoStep CPU, and whether the goals hold (error below
# both peers everywhere, igea CPU <= 1.0x TwoStep, |dV| <= 1e-3 % on closed meshes).
# On a shared machine CPU time is the steadier measure; the load average is printed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
meshproc=$root/build/bin/meshproc
meshes=""
out=/tmp/fires-smoothing-bench
set_list="fandisk.off:-0.6,igea.ply:0.8,bumpy-cube.obj:0.4"
seeds="1 2 3"
repeat=3
nlsdf_args=""
while (($#)); do
  case "$1" in
    --meshes) meshes=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --set) set_list=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --nlsdf-args) nlsdf_args=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "smoothing_bench.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$meshes" ]]; then
  for d in "${FIRES_SHARED_DIR:-}" "$root/../shared" /work/shared; do
    [[ -n "$d" && -d "$d/meshes" ]] && { meshes=$d/meshes; break; }
  done
fi
[[ -d "$meshes" ]] || { echo "smoothing_bench.sh: no meshes folder (pass --meshes DIR)" >&2; exit 2; }
[[ -x "$meshproc" ]] || { echo "smoothing_bench.sh: $meshproc is not built (run tools/setup.sh)" >&2; exit 2; }
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "smoothing_bench.sh: --repeat must be a positive integer" >&2; exit 2; }
for s in $seeds; do
  [[ "$s" =~ ^[0-9]+$ ]] || { echo "smoothing_bench.sh: --seeds must list non-negative integers" >&2; exit 2; }
done
IFS=',' read -r -a specs <<<"$set_list"
for spec in "${specs[@]}"; do
  file=${spec%%:*}
  [[ "$spec" == *:* && -f "$meshes/$file" ]] ||
    { echo "smoothing_bench.sh: --set entry '$spec' is not FILE:C with FILE in $meshes" >&2; exit 2; }
done

if ! command -v meshlabserver >/dev/null || ! command -v xvfb-run >/dev/null; then
  echo "smoothing_bench.sh: installing meshlab and xvfb (apt-get install -y meshlab xvfb) for the MeshLab peer" >&2
  sudo=""; [[ $(id -u) -ne 0 ]] && sudo=sudo
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq meshlab xvfb >/dev/null
fi
mkdir -p "$out"
cat > "$out/twostep.mlx" <<'X'
<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="TwoStep Smooth">
  <Param type="RichInt" value="3" name="stepSmoothNum"/>
  <Param type="RichFloat" value="60" name="normalThr"/>
  <Param type="RichInt" value="20" name="stepNormalNum"/>
  <Param type="RichInt" value="20" name="stepFitNum"/>
  <Param type="RichBool" value="false" name="Selected"/>
 </filter>
</FilterScript>
X
cat > "$out/taubin.mlx" <<'X'
<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Taubin Smooth">
  <Param type="RichFloat" value="0.5" name="lambda"/>
  <Param type="RichFloat" value="-0.53" name="mu"/>
  <Param type="RichInt" value="10" name="stepSmoothNum"/>
  <Param type="RichBool" value="false" name="Selected"/>
 </filter>
</FilterScript>
X

# best_time CMD...: runs CMD $repeat times; prints "WALL CPU": the fastest wall time and the
# smallest CPU time (user + sys of the whole process tree, MeshLab's including Xvfb), seconds.
best_time() {
  python3 - "$repeat" "$out/last.log" "$@" <<'P' || { echo "smoothing_bench.sh: failed: ${*}" >&2; tail -5 "$out/last.log" >&2; exit 1; }
import os, subprocess, sys, time
repeat, log, cmd = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
best_wall = best_cpu = None
for _ in range(repeat):
    before = os.times()
    t0 = time.monotonic()
    with open(log, "w") as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    wall = time.monotonic() - t0
    after = os.times()
    if rc != 0:
        sys.exit(1)
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    best_wall = wall if best_wall is None else min(best_wall, wall)
    best_cpu = cpu if best_cpu is None else min(best_cpu, cpu)
print("%.3f %.3f" % (best_wall, best_cpu))
P
}
field() { python3 -c "import json,sys; print(json.loads(sys.stdin.read().strip().splitlines()[-1])['$1'])"; }
ratio() { python3 -c "print('%.2e' % ($1 / $2))"; }
# ΔV of an open mesh is null in compare's JSON (no enclosed volume): "nan" here, "n/a" in tables.
dv_or_nan() { python3 -c "import sys; v = sys.argv[1]; print('nan' if v in ('None', 'nan') else v)" "$1"; }
fmt_dv() { python3 -c "import math, sys; v = float(sys.argv[1]); print('n/a' if math.isnan(v) else '%+.2e' % v)" "$1"; }

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start; $(meshlabserver --version 2>/dev/null | head -1 || true)"
echo "NL-SDF: meshproc smooth IN OUT --method nlsdf ${nlsdf_args}; timing: best of $repeat"
printf '\n| mesh | seed | method | normal error ° | mean dist / diag | max dist / diag | ΔV %% vs noisy | wall s | CPU s |\n|---|---|---|---|---|---|---|---|---|\n'
records=$out/records.txt
: >"$records"
for spec in "${specs[@]}"; do
  file=${spec%%:*}
  c=${spec#*:}
  name=${file%%.*}
  clean=$meshes/$file
  first=1
  for seed in $seeds; do
    noisy=$out/$name-$seed-noisy.ply
    "$meshproc" noise "$clean" "$noisy" --c1 "$c" --c2 "$c" --seed "$seed" --binary --json >/dev/null
    base=$("$meshproc" compare "$clean" "$noisy" --json)
    diag=$(field reference_bbox_diagonal <<<"$base")
    printf '| %s | %s | noisy (c = %s) | %.2f | %.2e | %.2e | 0 | | |\n' "$name" "$seed" "$c" \
      "$(field normal_error_deg_mean <<<"$base")" "$(ratio "$(field distance_mean <<<"$base")" "$diag")" \
      "$(ratio "$(field distance_max <<<"$base")" "$diag")"
    line="$name $seed"
    for method in nlsdf twostep taubin; do
      result=$out/$name-$seed-$method.ply
      case $method in
        # shellcheck disable=SC2086  # nlsdf_args is a list of flags
        nlsdf) t=$(best_time "$meshproc" smooth "$noisy" "$result" --method nlsdf $nlsdf_args) ;;
        *) t=$(best_time xvfb-run -a meshlabserver -i "$noisy" -o "$result" -s "$out/$method.mlx") ;;
      esac
      cmp=$("$meshproc" compare "$clean" "$result" --json)
      cin=$("$meshproc" compare "$noisy" "$result" --json)
      read -r wall cpu <<<"$t"
      err=$(field normal_error_deg_mean <<<"$cmp")
      dv=$(dv_or_nan "$(field volume_change_pct <<<"$cin")")
      printf '| %s | %s | %s | %.2f | %.2e | %.2e | %s | %.2f | %.2f |\n' "$name" "$seed" "$method" "$err" \
        "$(ratio "$(field distance_mean <<<"$cmp")" "$diag")" "$(ratio "$(field distance_max <<<"$cmp")" "$diag")" \
        "$(fmt_dv "$dv")" "$wall" "$cpu"
      line+=" $err $cpu $dv"
    done
    echo "$line" >>"$records"
    if ((first)); then  # MeshLab's fixed cost (xvfb-run, start-up, read, write) without a filter
      read -r io_wall io_cpu <<<"$(best_time xvfb-run -a meshlabserver -i "$noisy" -o "$out/$name-meshlab-io.ply")"
      printf '| %s | %s | *MeshLab load+save only* | | | | | %.2f | %.2f |\n' "$name" "$seed" "$io_wall" "$io_cpu"
      first=0
    fi
  done
done

python3 - "$records" <<'P'
import sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
print("\n| mesh | seed | NL-SDF ° | TwoStep ° | Taubin ° | NL-SDF/TwoStep | NL-SDF/Taubin | below both | CPU NL-SDF/TwoStep | NL-SDF ΔV % |")
print("|---|---|---|---|---|---|---|---|---|---|")
all_below, dv_ok, igea_cpu = True, True, []
for r in rows:
    name, seed = r[0], r[1]
    en, cn, dvn, e2, c2, _, et, _, _ = map(float, r[2:11])
    below = en < e2 and en < et
    all_below &= below
    closed = dvn == dvn  # nan: an open mesh
    if closed and abs(dvn) > 1e-3:
        dv_ok = False
    if name == "igea":
        igea_cpu.append(cn / c2)
    print(f"| {name} | {seed} | {en:.2f} | {e2:.2f} | {et:.2f} | {en/e2:.2f} | {en/et:.2f} | {'yes' if below else 'NO'} | "
          f"{cn/c2:.2f}x | {f'{dvn:+.1e}' if closed else 'n/a'} |")
print()
print(f"normal error below both MeshLab filters on every mesh and seed: {'yes' if all_below else 'NO'}")
if igea_cpu:
    print(f"igea CPU NL-SDF/TwoStep: max {max(igea_cpu):.2f}x over the seeds ({'<= 1.0x' if max(igea_cpu) <= 1.0 else 'ABOVE 1.0x'})")
print(f"|dV| of NL-SDF <= 1e-3 % on the closed meshes: {'yes' if dv_ok else 'NO'}")
P
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
