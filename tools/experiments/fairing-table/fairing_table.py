#!/usr/bin/env python3
"""Reproduces Table 2.2 of the thesis (§2.1, fairing results) with meshproc.

For fandisk (c1 = c2 = -0.6) and igea (c1 = c2 = 0.8) the noise-free mesh from ../shared/meshes
is perturbed by eq. 2.36 (docs/thesis-readings.md, fixed seed), then smoothed by MCF, BLF, SDF and NL-SDF
with the thesis's tau / n_MAX / sigma and lambda = 0.5, and each result is compared with the
noise-free mesh: volume change (the thesis's ΔV: against the noise-free volume, and also
against the noisy input the flow started from), mean face-normal error, mean and max
vertex-to-surface distance, and time (the flow alone and the whole meshproc process).
Table 2.2 gives no BLF parameters; BLF uses the SDF row's tau and n_MAX.
A second block runs every method with meshproc's defaults (tau by eq. 1.45). NL-SDF runs with
--weights thesis in both blocks (eq. 2.30, cotangent Laplacian): the table stays the thesis's;
meshproc's default NL-SDF rule (--weights guided) is measured by tools/bench/smoothing.

Usage: fairing_table.py [--meshes DIR] [--meshproc PATH] [--out DIR] [--seed N] [--only NAME]
Prints the table (Markdown) and writes it, with every JSON record, to OUT (default
/tmp/fires-fairing-table). Exit 0 on success, 2 on bad usage/input, 1 when a run fails.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))

# Table 2.2 (thesis): mesh -> (c, [(method, tau, n_max, sigma)])
THESIS = {
    "fandisk": ("fandisk.off", -0.6, [("mcf", 0.013, 10, None), ("blf", 0.139, 10, None),
                                      ("sdf", 0.139, 10, None), ("nlsdf", 0.139, 10, 0.6)]),
    "igea": ("igea.ply", 0.8, [("mcf", 0.146, 20, None), ("blf", 0.141, 20, None),
                               ("sdf", 0.141, 20, None), ("nlsdf", 0.141, 20, 0.6)]),
}
# Table 2.2 reported ΔV (%) for comparison.
THESIS_DV = {("fandisk", "mcf"): "8.11e-4", ("fandisk", "sdf"): "0.89e-4", ("fandisk", "nlsdf"): "0.92e-4",
             ("igea", "mcf"): "3.90e-4", ("igea", "sdf"): "0.02e-4", ("igea", "nlsdf"): "0.02e-4"}


def default_meshes():
    # Same search as tools/cmake/fires.cmake: $FIRES_SHARED_DIR, ../shared beside the checkout, /work/shared.
    for d in (os.environ.get("FIRES_SHARED_DIR"), os.path.join(ROOT, "..", "shared"), "/work/shared"):
        if d and os.path.isdir(os.path.join(d, "meshes")):
            return os.path.join(d, "meshes")
    return os.path.join(ROOT, "..", "shared", "meshes")


def run(meshproc, args):
    t0 = time.monotonic()
    p = subprocess.run([meshproc] + args + ["--json"], capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.stderr.write(p.stderr)
        raise RuntimeError("meshproc %s failed (exit %d)" % (" ".join(args), p.returncode))
    return json.loads(p.stdout.strip().splitlines()[-1]), wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--meshes", default=default_meshes())
    ap.add_argument("--meshproc", default=os.path.join(ROOT, "build", "bin", "meshproc"))
    ap.add_argument("--out", default="/tmp/fires-fairing-table")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", choices=sorted(THESIS), help="run one mesh only")
    a = ap.parse_args()
    if not os.access(a.meshproc, os.X_OK):
        sys.stderr.write("fairing_table.py: %s is not an executable; build first (tools/setup.sh).\n" % a.meshproc)
        return 2
    os.makedirs(a.out, exist_ok=True)
    records, lines = [], []
    head = ("| mesh | method | tau | n_MAX | sigma | ΔV % vs noise-free (thesis) | ΔV % vs noisy input | "
            "normal error ° | mean dist / diag | max dist / diag | flow s | process s |")
    sep = "|" + "---|" * 12
    for name in ([a.only] if a.only else ["fandisk", "igea"]):
        fname, c, rows = THESIS[name]
        clean = os.path.join(a.meshes, fname)
        if not os.path.exists(clean):
            sys.stderr.write("fairing_table.py: %s not found (pass --meshes).\n" % clean)
            return 2
        noisy = os.path.join(a.out, "%s-noisy.ply" % name)
        sys.stderr.write("fairing_table.py: %s: noise c1 = c2 = %g, seed %d\n" % (name, c, a.seed))
        run(a.meshproc, ["noise", clean, noisy, "--c1", str(c), "--c2", str(c), "--seed", str(a.seed), "--binary"])
        base, _ = run(a.meshproc, ["compare", clean, noisy])
        lines += ["", "### %s (c1 = c2 = %g, seed %d)" % (name, c, a.seed), "", head, sep]
        lines.append("| %s | noisy | | | | %+.4f | 0 | %.2f | %.2e | %.2e | | |" % (
            name, base["volume_change_pct"], base["normal_error_deg_mean"],
            base["distance_mean"] / base["reference_bbox_diagonal"], base["distance_max"] / base["reference_bbox_diagonal"]))
        for block, plist in (("thesis", rows), ("defaults", [(m, None, None, None) for m, _, _, _ in rows])):
            if block == "defaults":
                lines.append("| *meshproc defaults (tau by eq. 1.45)* | | | | | | | | | | | |")
            for method, tau, nmax, sigma in plist:
                out = os.path.join(a.out, "%s-%s-%s.ply" % (name, method, block))
                args = ["smooth", noisy, out, "--method", method, "--binary"]
                if tau is not None:
                    args += ["--tau", str(tau), "--iterations", str(nmax)]
                if sigma is not None:
                    args += ["--sigma", str(sigma)]
                if method in ("sdf", "nlsdf"):
                    args += ["--lambda", "0.5"]
                if method == "nlsdf":
                    args += ["--weights", "thesis"]  # eq. 2.30, not meshproc's default (guided) rule
                sys.stderr.write("fairing_table.py: %s %s (%s)\n" % (name, method, block))
                s, wall = run(a.meshproc, args)
                cmp_, _ = run(a.meshproc, ["compare", clean, out])
                cin, _ = run(a.meshproc, ["compare", noisy, out])
                rec = {"mesh": name, "block": block, "smooth": s, "compare": cmp_, "compare_to_input": cin, "process_seconds": wall}
                records.append(rec)
                diag = cmp_["reference_bbox_diagonal"]
                lines.append("| %s | %s | %.4g | %d | %s | %+.4f | %+.2e | %.2f | %.2e | %.2e | %.2f | %.2f |" % (
                    name, method.upper().replace("NLSDF", "NL-SDF"), s["tau"], s["iterations"],
                    ("%g" % s["sigma"]) if "sigma" in s and method == "nlsdf" else "-",
                    cmp_["volume_change_pct"], cin["volume_change_pct"], cmp_["normal_error_deg_mean"],
                    cmp_["distance_mean"] / diag, cmp_["distance_max"] / diag, s["flow_seconds"], wall))
    lines += ["", "Thesis Table 2.2 ΔV (%): " + ", ".join("%s %s %s" % (k[0], k[1], v) for k, v in THESIS_DV.items())]
    text = "\n".join(lines) + "\n"
    print(text)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write(text)
    with open(os.path.join(a.out, "records.json"), "w") as f:
        json.dump(records, f, indent=1)
    # The must-show: NL-SDF restores fandisk's sharp edges better than MCF and BLF.
    fan = {r["smooth"]["method"]: r["compare"]["normal_error_deg_mean"] for r in records
           if r["mesh"] == "fandisk" and r["block"] == "thesis"}
    if fan:
        ok = fan["nlsdf"] < fan["mcf"] and fan["nlsdf"] < fan["blf"]
        print("fandisk, thesis parameters: NL-SDF normal error %.2f° vs MCF %.2f°, BLF %.2f°: %s" % (
            fan["nlsdf"], fan["mcf"], fan["blf"], "NL-SDF lower" if ok else "NL-SDF NOT lower"))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except RuntimeError as e:
        sys.stderr.write("fairing_table.py: %s\n" % e)
        sys.exit(1)
