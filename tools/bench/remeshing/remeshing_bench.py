#!/usr/bin/env python3
"""Remeshing benchmark: `meshproc remesh` (adaptive default, uniform) against CGAL 5.5's
Polygon_mesh_processing::isotropic_remeshing, MeshLab's "Remeshing: Isotropic Explicit Remeshing"
and pmp-library 3.0's adaptive_remeshing, side by side in one run, on fandisk, bunny, horse,
armadillo and igea.

  tools/bench/remeshing/remeshing_bench.py [--meshes DIR] [--out DIR] [--repeat N] [--only NAME,...]
                                          [--pmp-src DIR] [--pmp-build DIR] [--feature-angle DEG]

Every output is judged the same way: V, smallest angle, the smallest angle outside narrow feature
sectors (and how many there are), % of angles below 30 degrees, % of interior vertices of valence 6
(`meshproc quality`), and CGAL's approximate Hausdorff distance both ways at 4000 samples per unit
of area (`fires-bench-remesh-cgal hausdorff`), as fractions of the bounding-box diagonal. Times are
whole-process (read + remesh + write), wall and CPU (user + sys of the process tree), best of
--repeat runs; MeshLab's include xvfb-run's start-up.

Peers (built or installed here when missing, never inside the repository):
  cgal     build/bin/fires-bench-remesh-cgal (cmake target, EXCLUDE_FROM_ALL; Debian libcgal-dev):
           3 iterations at the input's mean edge length, sharp edges (dihedral > --feature-angle)
           constrained, their corners fixed;
  meshlab  xvfb-run -a meshlabserver with an .mlx script (apt-get install meshlab xvfb when absent):
           target = the input's mean edge length, crease angle = --feature-angle, 10 iterations;
  pmp      pmp-library 3.0 adaptive_remeshing(min 0.001 d, max 0.05 d, error 0.001 d, 10 iterations,
           projection), d the diagonal; built from --pmp-src (default /work/peers/pmp/src, cloned from
           GitHub at tag 3.0.0 when absent) into --pmp-build (default /work/peers/pmp/build); sharp
           edges marked on fandisk only (the scans have none, and pmp has no noise filter).
Ours: `meshproc remesh` with no option (adaptive), with --error at 0.7, 1.5 and 2 times its default
(to read off the vertex count at pmp's Hausdorff distance by log–log interpolation), and
--method uniform.

Prints one Markdown table per mesh and the goal check of the adaptive default against pmp: at the
same Hausdorff distance (out -> in) no more vertices, min angle >= 25 degrees outside narrow feature
sectors, valence 6 >= 75 %, whole-process time <= pmp's. Writes results.json and table.md to --out.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
BUILD = os.path.join(ROOT, "build")
MESHPROC = os.path.join(BUILD, "bin", "meshproc")
CGAL = os.path.join(BUILD, "bin", "fires-bench-remesh-cgal")
MESHES = [("fandisk", "fandisk.off"), ("bunny", "bunny.obj"), ("horse", "horse.ply"),
          ("armadillo", "armadillo.obj"), ("igea", "igea.ply")]
PMP_ARGS = ("0.001", "0.05", "0.001")
DEFAULT_ERROR = 1e-3  # meshproc remesh's default ε / diagonal


def fail(msg, code=2):
    print("remeshing_bench.py: " + msg, file=sys.stderr)
    sys.exit(code)


def run(cmd, log):
    with open(log, "w") as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    if rc != 0:
        tail = open(log).read().splitlines()[-5:]
        fail("failed (exit %d): %s\n  %s" % (rc, " ".join(cmd), "\n  ".join(tail)), 1)
    return open(log).read()


def timed(cmd, repeat, log):
    """Best wall and CPU seconds of `repeat` runs of cmd (a whole process tree)."""
    best_wall = best_cpu = None
    for _ in range(repeat):
        before = os.times()
        t0 = time.monotonic()
        run(cmd, log)
        wall = time.monotonic() - t0
        after = os.times()
        cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
        best_wall = wall if best_wall is None else min(best_wall, wall)
        best_cpu = cpu if best_cpu is None else min(best_cpu, cpu)
    return best_wall, best_cpu


def last_json(text):
    return json.loads(text.strip().splitlines()[-1])


def ensure_cgal():
    print("building fires-bench-remesh-cgal (CGAL headers: a minute or two the first time)", file=sys.stderr)
    if not os.path.isfile(os.path.join(BUILD, "CMakeCache.txt")):
        fail("no build/ (run tools/setup.sh first)")
    rc = subprocess.call(["cmake", "--build", BUILD, "--target", "fires-bench-remesh-cgal"], stdout=subprocess.DEVNULL)
    if rc != 0 or not os.access(CGAL, os.X_OK):
        fail("could not build fires-bench-remesh-cgal (is libcgal-dev installed? apt-get install libcgal-dev)", 1)


def ensure_meshlab():
    if shutil.which("meshlabserver") and shutil.which("xvfb-run"):
        return
    print("installing meshlab and xvfb (apt-get install -y meshlab xvfb) for the MeshLab peer", file=sys.stderr)
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    if subprocess.call(sudo + ["apt-get", "install", "-y", "-qq", "meshlab", "xvfb"], env=env,
                       stdout=subprocess.DEVNULL) != 0:
        fail("could not install meshlab and xvfb", 1)


def ensure_pmp(src, build, out):
    """Builds pmp-library 3.0 (static, no viewer/tests/docs) and the peer driver; returns its path."""
    driver = os.path.join(build, "pmp_peer")
    lib = os.path.join(build, "libpmp.a")
    if not os.path.isdir(os.path.join(src, "src", "pmp")):
        print("fetching pmp-library 3.0 into " + src, file=sys.stderr)
        if subprocess.call(["git", "clone", "-q", "--depth", "1", "--branch", "3.0.0",
                            "https://github.com/pmp-library/pmp-library", src]) != 0:
            fail("pmp-library is not in %s and cannot be cloned (no network?): fetch it there" % src, 1)
    if not os.path.isfile(lib):
        print("building pmp-library in " + build + " (a few minutes)", file=sys.stderr)
        cfg = ["cmake", "-S", src, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DPMP_BUILD_EXAMPLES=OFF",
               "-DPMP_BUILD_TESTS=OFF", "-DPMP_BUILD_DOCS=OFF", "-DPMP_BUILD_VIS=OFF", "-DPMP_INSTALL=OFF",
               "-DPMP_STRICT_COMPILATION=OFF", "-DBUILD_SHARED_LIBS=OFF"]
        if shutil.which("ninja"):
            cfg += ["-G", "Ninja"]
        run(cfg, os.path.join(out, "pmp-cmake.log"))
        run(["cmake", "--build", build, "-j2"], os.path.join(out, "pmp-build.log"))
    source = os.path.join(HERE, "pmp_peer.cpp")
    if not os.access(driver, os.X_OK) or os.path.getmtime(driver) < os.path.getmtime(source):
        eigen = [os.path.join(src, "external", d) for d in sorted(os.listdir(os.path.join(src, "external")))
                 if d.startswith("eigen")]
        cmd = ["g++", "-O2", "-std=c++17", "-fopenmp", source, "-o", driver, "-I" + os.path.join(src, "src"),
               "-I" + build] + ["-I" + e for e in eigen[:1]] + [lib]
        run(cmd, os.path.join(out, "pmp-driver.log"))
    return driver


MLX = """<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Remeshing: Isotropic Explicit Remeshing">
  <Param type="RichInt" value="10" name="Iterations"/>
  <Param type="RichBool" value="false" name="Adaptive"/>
  <Param type="RichBool" value="false" name="SelectedOnly"/>
  <Param type="RichAbsPerc" value="{target}" min="0" max="{diag}" name="TargetLen"/>
  <Param type="RichFloat" value="{angle}" name="FeatureDeg"/>
  <Param type="RichBool" value="false" name="CheckSurfDist"/>
  <Param type="RichAbsPerc" value="{maxdist}" min="0" max="{diag}" name="MaxSurfDist"/>
  <Param type="RichBool" value="true" name="SplitFlag"/>
  <Param type="RichBool" value="true" name="CollapseFlag"/>
  <Param type="RichBool" value="true" name="SwapFlag"/>
  <Param type="RichBool" value="true" name="SmoothFlag"/>
  <Param type="RichBool" value="true" name="ReprojectFlag"/>
 </filter>
</FilterScript>
"""


def judge(reference, result, diag, angle, out):
    q = last_json(run([MESHPROC, "quality", result, "--feature-angle", str(angle), "--json"], os.path.join(out, "q.log")))
    h = run([CGAL, "hausdorff", reference, result], os.path.join(out, "h.log")).split()
    q["hausdorff_in_out_diag"] = float(h[0]) / diag
    q["hausdorff_out_in_diag"] = float(h[1]) / diag
    return q


def interpolate_vertices(points, target):
    """Vertex count at Hausdorff `target` from (hausdorff, vertices) points, log–log, by the two
    bracketing points (or the two nearest when target is outside)."""
    pts = sorted((math.log(h), math.log(v)) for h, v in points if h > 0 and v > 0)
    if len(pts) < 2:
        return None
    x = math.log(target)
    lo = max([p for p in pts if p[0] <= x], default=pts[0], key=lambda p: p[0])
    hi = min([p for p in pts if p[0] > x], default=pts[-1], key=lambda p: p[0])
    if lo == hi:
        lo, hi = (pts[0], pts[1]) if x < pts[0][0] else (pts[-2], pts[-1])
    if hi[0] == lo[0]:
        return math.exp(lo[1])
    return math.exp(lo[1] + (hi[1] - lo[1]) * (x - lo[0]) / (hi[0] - lo[0]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--meshes", default="")
    ap.add_argument("--out", default="/tmp/fires-remeshing-bench")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--only", default="")
    ap.add_argument("--pmp-src", default="/work/peers/pmp/src")
    ap.add_argument("--pmp-build", default="/work/peers/pmp/build")
    ap.add_argument("--feature-angle", type=float, default=44.0)
    a = ap.parse_args()
    if a.repeat < 1:
        fail("--repeat must be at least 1")
    meshes = a.meshes
    if not meshes:
        for d in (os.environ.get("FIRES_SHARED_DIR", ""), os.path.join(ROOT, "..", "shared"), "/work/shared"):
            if d and os.path.isdir(os.path.join(d, "meshes")):
                meshes = os.path.join(d, "meshes")
                break
    if not os.path.isdir(meshes):
        fail("no meshes folder (pass --meshes DIR)")
    if not os.access(MESHPROC, os.X_OK):
        fail(MESHPROC + " is not built (run tools/setup.sh)")
    os.makedirs(a.out, exist_ok=True)
    ensure_cgal()
    ensure_meshlab()
    pmp = ensure_pmp(os.path.abspath(a.pmp_src), os.path.abspath(a.pmp_build), a.out)
    selected = [m for m in MESHES if not a.only or m[0] in a.only.split(",")]
    load = open("/proc/loadavg").read().split()[:3]
    header = "machine: %d cores, load average %s at start; CGAL 5.5, MeshLab %s, pmp-library 3.0" % (
        os.cpu_count(), " ".join(load), "2020.09")
    print(header)
    records, tables, verdicts = [], [header, ""], []
    for name, file in selected:
        src = os.path.join(meshes, file)
        if not os.path.exists(src):
            fail(src + " not found")
        work = os.path.join(a.out, name)
        os.makedirs(work, exist_ok=True)
        # One input for everyone: the repaired mesh as ASCII OFF (bunny has unused vertices).
        ref = os.path.join(work, "input.off")
        info = last_json(run([MESHPROC, "repair", src, ref, "--json"], os.path.join(work, "repair.log")))
        diag = last_json(run([MESHPROC, "info", ref, "--json"], os.path.join(work, "info.log")))["mesh"]
        mean_edge, d = diag["edge_length_mean_m"], diag["bbox_diagonal_m"]
        features = a.feature_angle if name == "fandisk" else 0
        rows = []

        def add(label, cmd, result, tool):
            wall, cpu = timed(cmd, a.repeat, os.path.join(work, "run.log"))
            q = judge(ref, result, d, a.feature_angle, work)
            q.update({"mesh": name, "method": label, "tool": tool, "wall_s": wall, "cpu_s": cpu})
            rows.append(q)
            records.append(q)
            print("  %s %s: V %d, H out->in %.3g %%, %.1f s" % (name, label, q["vertices"],
                                                              100 * q["hausdorff_out_in_diag"], wall), file=sys.stderr)
            return q

        ours = add("ours adaptive (default)", [MESHPROC, "remesh", ref, os.path.join(work, "ours.off")],
                   os.path.join(work, "ours.off"), "ours")
        sweep = [(ours["hausdorff_out_in_diag"], ours["vertices"])]
        for f in (0.7, 1.5, 2.0):
            out = os.path.join(work, "ours-%g.off" % f)
            q = add("ours adaptive, ε = %g × default" % f,
                    [MESHPROC, "remesh", ref, out, "--error", repr(f * DEFAULT_ERROR * d)], out, "ours-sweep")
            sweep.append((q["hausdorff_out_in_diag"], q["vertices"]))
        add("ours uniform", [MESHPROC, "remesh", ref, os.path.join(work, "uniform.off"), "--method", "uniform"],
            os.path.join(work, "uniform.off"), "ours")
        add("CGAL isotropic_remeshing", [CGAL, "remesh", ref, os.path.join(work, "cgal.off"), "3",
                                         str(a.feature_angle)], os.path.join(work, "cgal.off"), "cgal")
        mlx = os.path.join(work, "meshlab.mlx")
        with open(mlx, "w") as f:
            f.write(MLX.format(target=mean_edge, diag=d, angle=a.feature_angle, maxdist=0.01 * d))
        add("MeshLab isotropic explicit", ["xvfb-run", "-a", "meshlabserver", "-i", ref, "-o",
                                           os.path.join(work, "meshlab.off"), "-s", mlx],
            os.path.join(work, "meshlab.off"), "meshlab")
        p = add("pmp adaptive_remeshing", [pmp, ref, os.path.join(work, "pmp.off"), str(features)] + list(PMP_ARGS),
                os.path.join(work, "pmp.off"), "pmp")
        at_pmp = interpolate_vertices(sweep, p["hausdorff_out_in_diag"])
        lines = ["### %s (%d vertices, diagonal %.4g)" % (name, info["validation_after"]["vertices"]
                                                          if "validation_after" in info else 0, d), "",
                 "| method | wall s | CPU s | V | H in→out % | H out→in % | min ° | min ° outside sectors (n) | "
                 "% < 30° | valence 6 % |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            lines.append("| %s | %.2f | %.2f | %d | %.3f | %.3f | %.1f | %.1f (%d) | %.2f | %.1f |" % (
                r["method"], r["wall_s"], r["cpu_s"], r["vertices"], 100 * r["hausdorff_in_out_diag"],
                100 * r["hausdorff_out_in_diag"], r["min_angle_deg"], r["min_angle_outside_narrow_sectors_deg"],
                r["narrow_sectors"], r["angles_below_30_pct"], r["valence6_pct"]))
        checks = {
            "V at pmp's H ≤ pmp's V": at_pmp is not None and at_pmp <= p["vertices"],
            "min angle ≥ 25° outside narrow sectors": ours["min_angle_outside_narrow_sectors_deg"] >= 25.0,
            "valence 6 ≥ 75 %": ours["valence6_pct"] >= 75.0,
            "wall time ≤ pmp's": ours["wall_s"] <= p["wall_s"],
        }
        lines.append("")
        lines.append("ours at pmp's H out→in (%.3f %%): %s vertices vs pmp %d (ratio %s); time ours/pmp %.2f wall, "
                     "%.2f CPU" % (100 * p["hausdorff_out_in_diag"], "%.0f" % at_pmp if at_pmp else "?", p["vertices"],
                                   "%.2f" % (at_pmp / p["vertices"]) if at_pmp else "?",
                                   ours["wall_s"] / p["wall_s"], ours["cpu_s"] / max(p["cpu_s"], 1e-9)))
        lines.append("goal: " + "; ".join("%s %s" % (k, "yes" if v else "NO") for k, v in checks.items()))
        verdicts.append((name, checks, at_pmp, p["vertices"]))
        lines.append("")
        print("\n".join(lines))
        tables += lines
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump(records, f, indent=1)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write("\n".join(tables) + "\n")
    met = [n for n, c, _, _ in verdicts if all(c.values())]
    missed = [n for n, c, _, _ in verdicts if not all(c.values())]
    print("goal met on %s; NOT met on %s" % (", ".join(met) or "none", ", ".join(missed) or "none"))


if __name__ == "__main__":
    main()
