#!/usr/bin/env bash
# Smoothing benchmark: NL-SDF (meshproc) against MeshLab's "TwoStep Smooth" and "Taubin Smooth"
# on the same noisy fandisk (c1 = c2 = -0.6) and igea (c1 = c2 = 0.8), in one run.
#   tools/bench/smoothing_bench.sh [--meshes DIR] [--out DIR] [--seed N] [--repeat N]
# Prints normal error, distance and whole-process wall time per method and the ratios
# NL-SDF / MeshLab. Installs meshlab and xvfb with apt-get when they are missing (DESIGN §8).
# MeshLab runs with its default filter parameters (TwoStep: 3 steps, 60°, 20 normal / 20 fit
# steps; Taubin: lambda 0.5, mu -0.53, 10 steps); NL-SDF with meshproc's defaults, 20 iterations
# on igea as in Table 2.2. Times are the best of --repeat runs (default 3), whole process:
# file read + smoothing + file write (MeshLab's also include xvfb-run's start-up).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
meshproc=$root/build/bin/meshproc
meshes=""
out=/tmp/fires-smoothing-bench
seed=1
repeat=3
while (($#)); do
  case "$1" in
    --meshes) meshes=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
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

now() { date +%s.%N; }
# best_time CMD...: runs CMD $repeat times, prints the fastest wall time in seconds.
best_time() {
  local best="" s e t
  for ((r = 0; r < repeat; r++)); do
    s=$(now)
    "$@" >"$out/last.log" 2>&1 || { echo "smoothing_bench.sh: failed: $*" >&2; tail -5 "$out/last.log" >&2; exit 1; }
    e=$(now)
    t=$(python3 -c "print($e - $s)")
    if [[ -z "$best" ]] || python3 -c "import sys; sys.exit(0 if $t < $best else 1)"; then best=$t; fi
  done
  echo "$best"
}
field() { python3 -c "import json,sys; print(json.loads(sys.stdin.read().strip().splitlines()[-1])['$1'])"; }

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start; $(meshlabserver --version 2>/dev/null | head -1 || true)"
printf '\n| mesh | method | normal error ° | mean dist / diag | max dist / diag | ΔV %% vs noisy | wall s |\n|---|---|---|---|---|---|---|\n'
summary=""
for spec in "fandisk.off -0.6 10" "igea.ply 0.8 20"; do
  read -r file c iters <<<"$spec"
  name=${file%%.*}
  clean=$meshes/$file
  noisy=$out/$name-noisy.ply
  "$meshproc" noise "$clean" "$noisy" --c1 "$c" --c2 "$c" --seed "$seed" --binary --json >/dev/null
  base=$("$meshproc" compare "$clean" "$noisy" --json)
  diag=$(field reference_bbox_diagonal <<<"$base")
  printf '| %s | noisy | %.2f | %.2e | %.2e | 0 | |\n' "$name" "$(field normal_error_deg_mean <<<"$base")" \
    "$(python3 -c "print($(field distance_mean <<<"$base") / $diag)")" "$(python3 -c "print($(field distance_max <<<"$base") / $diag)")"
  declare -A err=() wall=()
  for method in nlsdf twostep taubin; do
    result=$out/$name-$method.ply
    case $method in
      nlsdf) t=$(best_time "$meshproc" smooth "$noisy" "$result" --method nlsdf --iterations "$iters" --binary) ;;
      *) t=$(best_time xvfb-run -a meshlabserver -i "$noisy" -o "$result" -s "$out/$method.mlx") ;;
    esac
    cmp=$("$meshproc" compare "$clean" "$result" --json)
    cin=$("$meshproc" compare "$noisy" "$result" --json)
    err[$method]=$(field normal_error_deg_mean <<<"$cmp")
    wall[$method]=$t
    printf '| %s | %s | %.2f | %.2e | %.2e | %+.2e | %.2f |\n' "$name" "$method" "${err[$method]}" \
      "$(python3 -c "print($(field distance_mean <<<"$cmp") / $diag)")" "$(python3 -c "print($(field distance_max <<<"$cmp") / $diag)")" \
      "$(field volume_change_pct <<<"$cin")" "$t"
  done
  summary+=$(python3 - "$name" "${err[nlsdf]}" "${err[twostep]}" "${err[taubin]}" "${wall[nlsdf]}" "${wall[twostep]}" "${wall[taubin]}" <<'P'
import sys
n, en, e2, et, tn, t2, tt = sys.argv[1], *map(float, sys.argv[2:])
print(f"{n}: normal error NL-SDF/TwoStep {en/e2:.2f}, NL-SDF/Taubin {en/et:.2f} ({'better than both' if en < e2 and en < et else 'NOT better than both'}); "
      f"time NL-SDF/TwoStep {tn/t2:.2f}x, NL-SDF/Taubin {tn/tt:.2f}x")
P
)$'\n'
done
printf '\n%s' "$summary"
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
