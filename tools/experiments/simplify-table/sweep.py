#!/usr/bin/env python3
"""Settings sweep behind the defaults of `simplify` (issue 7: "if the p-Laplacian clustering makes
a goal unreachable at the thesis's defaults, find the setting that meets it").

Runs build/bin/simplify --dist (our exact vertex-to-surface distance, which agrees with MeshLab's
Hausdorff filter to all printed digits, see run.py) for each setting on the Table 2.4/2.5 rows and
prints, per row, the worst ratio of max/mean/RMS to the better peer of a run.py results.json
(<= 1 on a row: every metric at least as good as both peers), plus the CPU seconds.

usage: sweep.py RESULTS_JSON [--build DIR] [--meshes DIR] [--settings "name=args;..."]
"""
import argparse, json, os, resource, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, '..', '..', '..'))
SETTINGS = [
    ('default', ''),
    ('no-smoothing', '--no-smoothing'),
    ('guide b=0.1', '--exp-length 0.1'),
    ('guide b=0.3', '--exp-length 0.3'),
    ('guide b=1', '--exp-length 1'),
    ('no-smooth b=0.3', '--no-smoothing --exp-length 0.3'),
    ('move b=0', '--clustering move'),
    ('move b=1', '--clustering move --exp-length 1'),
    ('thesis (nlev 3, move, a=b=1)', '--iterations 3 --clustering move --exp-length 1'),
    ('App. A literal (all exps 0)', '--exp-garland 0'),
    ('nlev 1', '--iterations 1'),
    ('nlev 3', '--iterations 3'),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('results')
    ap.add_argument('--build', default=os.path.join(ROOT, 'build'))
    ap.add_argument('--meshes', default=None)
    ap.add_argument('--settings', default=None)
    a = ap.parse_args()
    results = json.load(open(a.results))
    meshes = a.meshes or next(d for d in (os.environ.get('FIRES_SHARED_DIR', ''), os.path.join(ROOT, '..', 'shared'),
                                          '/work/shared') if d and os.path.isdir(d + '/meshes')) + '/meshes'
    settings = SETTINGS if not a.settings else [tuple(s.split('=', 1)) for s in a.settings.split(';')]
    simplify = os.path.join(a.build, 'bin', 'simplify')
    rows = [(r['mesh'], r['percentage'], {k: min(r['algos'][p]['meshlab_hausdorff'][k] for p in ('meshlab', 'openmesh'))
                                          for k in ('max', 'mean', 'rms')}) for r in results]
    print('| setting | ' + ' | '.join('%s %g' % (m.split('.')[0], p) for m, p, _ in rows) + ' | rows met | cpu s |')
    print('|---' * (len(rows) + 3) + '|')
    for name, args in settings:
        cells, met, cpu = [], 0, 0.0
        for mesh, pct, best in rows:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            out = subprocess.run([simplify, '--in', os.path.join(meshes, mesh), '--percentage', '%g' % pct, '--dist',
                                  '--json'] + args.split(), capture_output=True, text=True)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu += (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            if out.returncode != 0:
                cells.append('exit %d' % out.returncode)
                continue
            h = json.loads(out.stdout.strip().splitlines()[-1])['hausdorff']
            worst = max(round(h[k], 6) / best[k] for k in ('max', 'mean', 'rms'))
            met += worst <= 1.0
            cells.append('%.2f' % worst)
        print('| %s | %s | %d/%d | %.1f |' % (name, ' | '.join(cells), met, len(rows), cpu), flush=True)


if __name__ == '__main__':
    main()
