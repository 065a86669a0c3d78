#!/usr/bin/env python3
"""Test of tools/check-layering.py: on a temporary copy of the tree's C++ files, each deliberately
broken include (one per rule) must make the check fail with a line naming the file and the rule,
and the copy without it must not show that line.

  test_check_layering.py [--root DIR]
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CHECK = os.path.normpath(os.path.join(HERE, "..", "check-layering.py"))


def run_check(root):
    r = subprocess.run([sys.executable, CHECK, "--root", root, "--quiet"], capture_output=True, text=True, timeout=120)
    return r.returncode, set(l for l in r.stdout.splitlines() if l.strip())


def copy_sources(src_root, dst_root):
    sys.path.insert(0, os.path.dirname(CHECK))
    import importlib.util
    spec = importlib.util.spec_from_file_location("check_layering", CHECK)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    files = mod.collect_files(src_root)
    for rel in files:
        dst = os.path.join(dst_root, rel)
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        shutil.copyfile(os.path.join(src_root, rel), dst)
    return files


def first(files, pred, what):
    for f in files:
        if pred(f):
            return f
    raise SystemExit("test_check_layering: the tree has no %s to break" % what)


def append_include(root, rel, include):
    path = os.path.join(root, rel)
    with open(path, encoding="utf-8") as f:
        text = f.read()
    with open(path, "w", encoding="utf-8") as f:
        f.write(text + "\n#include \"%s\"\n" % include)
    return text.count("\n") + 2  # line of the added include


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def header_of(rel):
    """`fires/x/y.hpp` for a header under an include root (include/ or a node's lib/)."""
    parts = rel.split("/")
    return "/".join(parts[parts.index("fires"):]) if "fires" in parts else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", default=os.path.normpath(os.path.join(HERE, "..", "..")))
    args = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="fires-layering-") as base:
        pristine = os.path.join(base, "pristine")
        files = copy_sources(args.root, pristine)
        rc, before = run_check(pristine)
        print("unmodified copy: exit %d, %d violation(s)" % (rc, len(before)))
        if rc == 0 and before:
            raise SystemExit("FAIL: exit 0 while printing violations")

        geometry_src = first(files, lambda f: f.startswith("geometry/src/") and f.endswith(".cpp"), "geometry source")
        runtime_header = first(files, lambda f: f.startswith("graph/runtime/include/fires/runtime/"), "runtime header")
        launch_header = first(files, lambda f: f.startswith("graph/launch/include/fires/launch/"), "launch header")
        runtime_src = first(files, lambda f: f.startswith("graph/runtime/src/"), "runtime source")
        node_lib = lambda f: f.startswith("nodes/") and f.split("/")[2] in ("include", "src", "lib") and \
            f.endswith((".cpp", ".hpp"))
        node_a_src = first(files, lambda f: node_lib(f) and f.endswith(".cpp"), "node library source")
        node_a = node_a_src.split("/")[1]
        node_b_header = first(files, lambda f: node_lib(f) and f.endswith(".hpp") and f.split("/")[1] != node_a and
                              header_of(f), "header of a second node")

        cases = [
            ("geometry includes the runtime", geometry_src, header_of(runtime_header), "geometry includes the runtime"),
            ("a node library includes the runtime", node_a_src, header_of(runtime_header),
             "node library %s includes the runtime" % node_a),
            ("a node includes another node", node_a_src, header_of(node_b_header),
             "node %s includes %s of node %s" % (node_a, header_of(node_b_header), node_b_header.split("/")[1])),
            ("the runtime includes launch", runtime_src, header_of(launch_header), "which comes after it"),
            ("an include cycle", None, None, "include cycle between files"),
        ]
        failures = 0
        for i, (name, rel, include, expect) in enumerate(cases):
            broken = os.path.join(base, "case%d" % i)
            shutil.copytree(pristine, broken)
            if rel:
                line = append_include(broken, rel, include)
                where = "%s:%d:" % (rel, line)
            else:
                write(broken, "geometry/include/fires/geometry/layering_cycle_a.hpp",
                      "#pragma once\n#include \"fires/geometry/layering_cycle_b.hpp\"\n")
                write(broken, "geometry/include/fires/geometry/layering_cycle_b.hpp",
                      "#pragma once\n#include \"fires/geometry/layering_cycle_a.hpp\"\n")
                where = "geometry/include/fires/geometry/layering_cycle_a.hpp:"
            rc, after = run_check(broken)
            new = sorted(after - before)
            hit = [l for l in new if l.startswith(where) and expect in l]
            ok = rc == 1 and hit
            print("%s: %s (exit %d)%s" % ("ok" if ok else "FAIL", name, rc, ("\n  " + hit[0]) if hit else ""))
            if not ok:
                failures += 1
                print("  expected a new line starting %r containing %r; new lines:\n    %s" %
                      (where, expect, "\n    ".join(new) or "(none)"))
            shutil.rmtree(broken)
        if failures:
            print("test_check_layering: %d case(s) failed" % failures)
            return 1
        print("test_check_layering: all %d broken includes detected" % len(cases))
        return 0


if __name__ == "__main__":
    sys.exit(main())
