#!/usr/bin/env python3
"""Prints the deformation benchmark table from run.sh's JSON lines (OUT/<mesh>/{ours,cgal}.jsonl)
with the ratios to CGAL ARAP and the issue's goals at 10k vertices (rocker-arm):
linear methods <= 2 ms per frame and setup <= 2x CGAL's; Laplacian editing <= 16 ms per frame;
total curvature <= 33 ms per frame, converged within 10 frames of the handle stopping."""
import json
import os
import sys


def load(path):
    with open(path) as f:
        return [json.loads(l) for l in f if l.strip()]


def main(out):
    for mesh in sorted(os.listdir(out)):
        d = os.path.join(out, mesh)
        if not os.path.isfile(os.path.join(d, "ours.jsonl")):
            continue
        proto = json.load(open(os.path.join(d, "protocol.json")))
        rows = load(os.path.join(d, "ours.jsonl")) + load(os.path.join(d, "cgal.jsonl"))
        arap = next((r for r in rows if r["method"] == "cgal-arap"), None)
        print(f"\n### {mesh}: {proto['vertices']} vertices, |F| {proto['fixed']}, |H| {proto['handle']}, "
              f"{proto['frames']} frames of {100 * max(abs(x) for x in proto['step']) / proto['height']:.0f} % of the height\n")
        print("| method | setup ms CPU (wall) | × CGAL ARAP setup | frame ms CPU mean / max (wall mean) | iterations / frame "
              "| frames to converge after stop | edge-length change RMS % | dihedral change ° | ARAP energy | × CGAL ARAP energy "
              "| goal |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        ten_k = proto["vertices"] < 20000
        for r in rows:
            setup = 1e3 * r["setup_cpu_s"]
            sr = r["setup_cpu_s"] / arap["setup_cpu_s"] if arap else float("nan")
            er = r["arap_energy"] / arap["arap_energy"] if arap and arap.get("arap_energy") else float("nan")
            settle = r.get("settle_frames")
            goal = ""
            m, f = r["method"], r["frame_cpu_ms_mean"]
            if ten_k:
                if m in ("stretch", "bend", "combined"):
                    ok = r["frame_cpu_ms_max"] <= 2 and sr <= 2
                    goal = f"≤ 2 ms, setup ≤ 2× CGAL: {'yes' if ok else 'NO'}"
                elif m == "laplacian" and r["label"].endswith("budget"):
                    ok = r["frame_cpu_ms_max"] <= 16
                    goal = f"≤ 16 ms: {'yes' if ok else 'NO'}"
                elif m.startswith("total") and r["label"].endswith("budget"):
                    ok = r["frame_cpu_ms_max"] <= 33 and settle is not None and settle <= 10
                    goal = f"≤ 33 ms, settle ≤ 10: {'yes' if ok else 'NO'}"
            print(f"| {r['label']} | {setup:.0f} ({1e3 * r['setup_wall_s']:.0f}) | {sr:.2f} | "
                  f"{f:.2f} / {r['frame_cpu_ms_max']:.2f} ({r['frame_wall_ms_mean']:.1f}) | "
                  f"{r['iterations_per_frame_mean']:.1f} | {'-' if settle is None else settle} | "
                  f"{r['edge_length_change_rms_pct']:.2f} | {r['dihedral_change_deg_mean']:.3f} | "
                  f"{r['arap_energy']:.4g} | {er:.2f} | {goal} |")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: summarise.py OUT", file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1])
