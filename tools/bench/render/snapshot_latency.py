#!/usr/bin/env python3
"""Release → snapshot latency of the main job, split into the renderer's stages (docs/latency-budget.md).

  tools/bench/render/snapshot_latency.py [--runs N] [--sessions charger,bottle] [--fires build/bin/fires]
                                         [--out DIR] [--summarise DIR...]

Runs `fires sketch --headless --session S --out DIR/S-<i> --json` N times per session (whole graph, V2),
prints each run's load average before and after, wall and CPU time (user + system of the launcher and
every node) and report.json's release → surface / → snapshot p50/p95/max, then, pooled over the runs of
a session, the parts of the budget (from report.json's per_stroke) and the renderer's stages (from the
`timing_ns` in every surface-<revision>.json). --summarise only reads finished run folders.
"""
import argparse
import glob
import json
import math
import os
import resource
import subprocess
import sys
import time

STAGES = [
    ("posted → frame (wait for the render thread)", "surface_posted", "frame"),
    ("frame → installed (mesh, curvature colours)", "frame", "installed"),
    ("installed → drawn (GL calls, overlay)", "installed", "drawn"),
    ("drawn → read (drawing finishes, readback)", "drawn", "read"),
    ("read → encoded (PNG encode)", "read", "encoded"),
    ("encoded → written (temp file, fsync, rename)", "encoded", "written"),
    ("posted → written (renderer total)", "surface_posted", "written"),
]


def pct(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, max(0, math.ceil(q * len(v)) - 1))] if v else float("nan")


def row(name, values):
    if not values:
        return f"| {name} | – | – | – | 0 |"
    return f"| {name} | {pct(values, 0.5):.0f} | {pct(values, 0.95):.0f} | {max(values):.0f} | {len(values)} |"


def summarise(folders):
    parts = {k: [] for k in ("release → curve", "curve → network", "network → surface", "surface → PNG written",
                             "release → surface published", "release → snapshot written")}
    stages = {name: [] for name, _, _ in STAGES}
    for d in folders:
        with open(os.path.join(d, "report.json")) as f:
            report = json.load(f)
        for s in report.get("per_stroke", []):
            if "to_curve_ms" in s:
                parts["release → curve"].append(s["to_curve_ms"])
            if "to_network_ms" in s and "to_curve_ms" in s:
                parts["curve → network"].append(s["to_network_ms"] - s["to_curve_ms"])
            if "to_surface_ms" in s and "to_network_ms" in s:
                parts["network → surface"].append(s["to_surface_ms"] - s["to_network_ms"])
                parts["release → surface published"].append(s["to_surface_ms"])
            if "to_snapshot_ms" in s and "to_surface_ms" in s:
                parts["surface → PNG written"].append(s["to_snapshot_ms"] - s["to_surface_ms"])
                parts["release → snapshot written"].append(s["to_snapshot_ms"])
        for path in glob.glob(os.path.join(d, "surface-*.json")):
            with open(path) as f:
                t = json.load(f).get("timing_ns")
            if not t or not t.get("surface_posted"):
                continue
            for name, a, b in STAGES:
                stages[name].append((t[b] - t[a]) / 1e6)
    print("| part (ms, pooled over the runs) | p50 | p95 | max | samples |\n|---|---|---|---|---|")
    for k, v in parts.items():
        print(row(k, v))
    print("| renderer stage (ms) | p50 | p95 | max | samples |\n|---|---|---|---|---|")
    for name, _, _ in STAGES:
        print(row(name, stages[name]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--sessions", default="charger,bottle")
    ap.add_argument("--fires", default="build/bin/fires")
    ap.add_argument("--out", default="snapshot-latency")
    ap.add_argument("--summarise", nargs="*", help="only summarise these finished run folders")
    a = ap.parse_args()
    if a.summarise:
        summarise(a.summarise)
        return 0
    if a.runs < 1 or not os.access(a.fires, os.X_OK):
        print(f"snapshot_latency: need --runs >= 1 and an executable --fires (got '{a.fires}').", file=sys.stderr)
        return 2
    for session in a.sessions.split(","):
        folders = []
        for i in range(1, a.runs + 1):
            out = os.path.join(a.out, f"{session}-{i}")
            load0 = os.getloadavg()[0]
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.monotonic()
            p = subprocess.run([a.fires, "sketch", "--headless", "--session", session, "--out", out, "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
            wall = time.monotonic() - t0
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            if p.returncode != 0:
                print(f"{session} run {i}: fires sketch exited {p.returncode}", file=sys.stderr)
                return 1
            r = json.loads(p.stdout.strip().splitlines()[-1])
            s, n = r["release_to_surface_ms"], r["release_to_snapshot_ms"]
            print(f"{session} run {i}: load {load0:.1f} → {os.getloadavg()[0]:.1f}, wall {wall:.1f} s, CPU {cpu:.1f} s, "
                  f"genus {r['genus']}, rejected {len(r['rejected'])}; release → surface p50/p95/max "
                  f"{s['p50']:.0f}/{s['p95']:.0f}/{s['max']:.0f} ms, → snapshot {n['p50']:.0f}/{n['p95']:.0f}/"
                  f"{n['max']:.0f} ms", flush=True)
            folders.append(out)
        print(f"{session}, {a.runs} runs:")
        summarise(folders)
    return 0


if __name__ == "__main__":
    sys.exit(main())
