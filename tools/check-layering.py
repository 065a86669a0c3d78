#!/usr/bin/env python3
"""Checks the include layering of docs/architecture.md §3 over every C++ file of the tree.

  tools/check-layering.py [--root DIR] [--quiet]

Fails (exit 1, one line per violation: FILE:LINE: what) when
  - a file of node X includes a header of another node Y;
  - a node library (nodes/*/include, src or lib) includes the runtime side (fires/runtime,
    fires/graph_file, fires/recording, fires/launch) or ZeroMQ;
  - geometry, vision, motion, render, msgs or yaml (their include/ and src/) include the runtime
    side or ZeroMQ;
  - a runtime-side library includes one after it in the order runtime, graph_file, recording,
    launch;
  - any include cycle appears: between files, or between libraries.
Exit 0 when the tree is clean, 2 for bad usage.

Violations listed in tools/layering-pending.txt (one "FILE: what" a line, without the line number)
are known and being removed: they are printed as pending and do not fail the check; a listed line
that no longer occurs is printed so it can be deleted.
"""

import argparse
import os
import re
import sys
from collections import defaultdict

SOURCE_EXT = (".cpp", ".cc", ".hpp", ".h")
SKIP_DIRS = {".git", "node_modules", "__pycache__"}
RUNTIME_SIDE = ["runtime", "graph_file", "recording", "launch"]  # dependency order
LOW_LIBS = {"geometry", "vision", "motion", "render", "msgs", "yaml"}
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


class Unit:
    """Where a file belongs: a component (library, node, program) and its part (lib, test, main)."""

    def __init__(self, component, part):
        self.component = component  # e.g. "geometry", "node:triangulator", "runtime", "program:tools/simplify"
        self.part = part  # "lib", "test" or "program"

    @property
    def library(self):
        return self.component if self.part == "lib" else None


def classify(rel):
    parts = rel.split("/")
    top = parts[0]
    if top == "nodes" and len(parts) >= 3:
        node = "node:" + parts[1]
        if parts[2] in ("include", "src", "lib", "msg"):
            return Unit(node, "lib")
        if parts[2] == "tests":
            return Unit(node, "test")
        return Unit(node, "program")
    if top == "graph" and len(parts) >= 3:
        if parts[1] in RUNTIME_SIDE:
            return Unit(parts[1], "test" if parts[2] == "tests" else "lib")
        return Unit("program:graph/" + parts[1], "program")
    if top in LOW_LIBS or top == "firmware-sim":
        if len(parts) >= 2 and parts[1] == "tests":
            return Unit(top, "test")
        if len(parts) >= 2 and parts[1] in ("include", "src"):
            return Unit(top, "lib")
        return Unit(top, "program")
    if top == "tests":
        if len(parts) >= 2 and parts[1] == "support":
            return Unit("test-support", "lib")
        return Unit("tests", "test")
    if top == "tools" and len(parts) >= 2:
        return Unit("program:tools/" + parts[1], "program")
    return Unit("program:" + top, "program")


def is_build_dir(name):
    return name == "build" or name.startswith("build-") or name.startswith("cmake-build")


def collect_files(root):
    files = []
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        dirnames[:] = sorted(d for d in dirnames if d not in SKIP_DIRS and not d.startswith(".") and not is_build_dir(d))
        for f in sorted(filenames):
            if f.endswith(SOURCE_EXT):
                files.append(os.path.normpath(os.path.join(rel_dir, f)).replace(os.sep, "/"))
    return files


def parse_includes(root, rel):
    out = []
    try:
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
            in_block_comment = False
            for lineno, line in enumerate(f, 1):
                stripped = line.strip()
                if in_block_comment:
                    if "*/" in stripped:
                        in_block_comment = False
                    continue
                if stripped.startswith("/*") and "*/" not in stripped:
                    in_block_comment = True
                    continue
                m = INCLUDE_RE.match(line)
                if m:
                    out.append((lineno, m.group(1), m.group(2)))
    except OSError:
        pass
    return out


class Tree:
    def __init__(self, root):
        self.root = root
        self.files = collect_files(root)
        self.file_set = set(self.files)
        # "fires/x/y.hpp" -> files ending with it (headers under any include root)
        self.by_suffix = defaultdict(list)
        for rel in self.files:
            parts = rel.split("/")
            for i in range(1, len(parts)):
                self.by_suffix["/".join(parts[i:])].append(rel)

    def resolve(self, including, kind, target):
        """Files of the tree an include can mean ([] for system or generated headers)."""
        if kind == '"':
            local = os.path.normpath(os.path.join(os.path.dirname(including), target)).replace(os.sep, "/")
            if local in self.file_set:
                return [local]
        if target.startswith("fires/"):
            return self.by_suffix.get(target, [])
        if kind == '"':
            # an include root of the same component (e.g. tests/support on the include path)
            hits = self.by_suffix.get(target, [])
            return hits if len(hits) == 1 else []
        return []


def runtime_side_of(unit):
    return unit.component if unit.part == "lib" and unit.component in RUNTIME_SIDE else None


def find_cycles(edges):
    """Elementary cycles reported once each (as the strongly connected components with >1 member or a self loop)."""
    index, low, on_stack, stack, result = {}, {}, set(), [], []
    counter = [0]
    sys.setrecursionlimit(max(10000, sys.getrecursionlimit()))

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in edges.get(v, ()):
                result.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return result


def check(root):
    tree = Tree(root)
    problems = []
    file_edges = defaultdict(set)
    lib_edges = defaultdict(set)
    lib_edge_example = {}
    checked = 0
    for rel in tree.files:
        unit = classify(rel)
        for lineno, kind, target in parse_includes(root, rel):
            where = "%s:%d" % (rel, lineno)
            is_zmq = kind == "<" and target in ("zmq.hpp", "zmq.h", "zmq_addon.hpp")
            targets = tree.resolve(rel, kind, target)
            checked += 1
            if is_zmq:
                if unit.part == "lib" and unit.component.startswith("node:"):
                    problems.append("%s: node library %s includes ZeroMQ <%s>" % (where, unit.component[5:], target))
                elif unit.part == "lib" and unit.component in LOW_LIBS:
                    problems.append("%s: %s includes ZeroMQ <%s>" % (where, unit.component, target))
            for t in targets:
                if t == rel:
                    continue
                file_edges[rel].add(t)
                tu = classify(t)
                # node X -> node Y
                if unit.component.startswith("node:") and tu.component.startswith("node:") and \
                        unit.component != tu.component:
                    problems.append("%s: node %s includes %s of node %s" %
                                    (where, unit.component[5:], target, tu.component[5:]))
                t_rt = runtime_side_of(tu)
                if t_rt:
                    if unit.part == "lib" and unit.component.startswith("node:"):
                        problems.append("%s: node library %s includes the runtime (%s)" %
                                        (where, unit.component[5:], target))
                    elif unit.part == "lib" and unit.component in LOW_LIBS:
                        problems.append("%s: %s includes the runtime (%s)" % (where, unit.component, target))
                    u_rt = runtime_side_of(unit)
                    if u_rt and RUNTIME_SIDE.index(t_rt) > RUNTIME_SIDE.index(u_rt):
                        problems.append("%s: %s includes %s, which comes after it (order: %s)" %
                                        (where, u_rt, target, " -> ".join(RUNTIME_SIDE)))
                if unit.library and tu.library and unit.library != tu.library:
                    lib_edges[unit.library].add(tu.library)
                    lib_edge_example.setdefault((unit.library, tu.library), where)
    for cyc in find_cycles(file_edges):
        problems.append("%s: include cycle between files: %s" % (cyc[0], " <-> ".join(cyc)))
    for cyc in find_cycles(lib_edges):
        members = set(cyc)
        examples = ["%s (%s -> %s)" % (lib_edge_example[(a, b)], a, b) for a in cyc for b in sorted(lib_edges[a])
                    if b in members]
        problems.append("%s: include cycle between libraries %s: %s" %
                        (examples[0].split(" ")[0], ", ".join(cyc), "; ".join(examples)))
    return problems, len(tree.files), checked


def without_line(problem):
    """'FILE:LINE: what' -> 'FILE: what' (line numbers move as files change)."""
    return re.sub(r"^([^:]+):\d+:", r"\1:", problem)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")),
                    help="repository root (default: the one holding this script)")
    ap.add_argument("--quiet", action="store_true", help="print only violations")
    ap.add_argument("--pending", help="known violations (default: ROOT/tools/layering-pending.txt when present)")
    args = ap.parse_args()
    if not os.path.isdir(args.root):
        print("check-layering: %s is not a directory" % args.root, file=sys.stderr)
        return 2
    pending_file = args.pending or os.path.join(args.root, "tools", "layering-pending.txt")
    pending = set()
    if os.path.isfile(pending_file):
        with open(pending_file, encoding="utf-8") as f:
            pending = {l.strip() for l in f if l.strip() and not l.lstrip().startswith("#")}
    elif args.pending:
        print("check-layering: no pending list %s" % args.pending, file=sys.stderr)
        return 2
    problems, nfiles, nincludes = check(args.root)
    known = [p for p in problems if without_line(p) in pending]
    problems = [p for p in problems if without_line(p) not in pending]
    for p in known:
        print("pending: " + p, file=sys.stderr)
    for k in sorted(pending - {without_line(p) for p in known}):
        print("check-layering: listed in %s but no longer found (delete the line): %s" %
              (os.path.relpath(pending_file, args.root), k), file=sys.stderr)
    for p in problems:
        print(p)
    if problems:
        print("check-layering: %d violation(s) of docs/architecture.md §3" % len(problems), file=sys.stderr)
        return 1
    if not args.quiet:
        print("check-layering: %d files, %d includes, no violation%s" %
              (nfiles, nincludes, " (%d pending)" % len(known) if known else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
