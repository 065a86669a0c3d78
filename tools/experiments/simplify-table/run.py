#!/usr/bin/env python3
"""Tables 2.4/2.5 of the thesis re-run against today's peers (issue 7).

For every row (mesh, % of edges removed) it runs, each as its own process:
  ours      build/bin/simplify --in MESH --percentage P --out ... (project defaults)
  thesis    the same with the thesis's experimental setting (§2.4.3: nlev = 3, alpha = beta = 1,
            p-Laplacian clustering on, decimating the moved mesh)
  meshlab   MeshLab 2020.09 "Quadric Edge Collapse Decimation" to ours' face count (docs/architecture.md §8)
  openmesh  OpenMesh 9 DecimaterT + ModQuadricT (build/bin/simplify-peer-openmesh, Release) to
            ours' face count
and measures every output twice: MeshLab's "Hausdorff Distance" filter (SampledMesh = original,
TargetMesh = simplified, vertices only: the thesis's one-sided measure) and build/bin/simplify-check
(our exact BVH distance, manifoldness, flipped faces, smallest angle). Times are whole-process
wall-clock (median of --repeat runs) with CPU seconds and peak RSS from wait4().

Installs meshlab and xvfb with apt-get when missing (and says so). Writes results.json and
table.md into --work (default build/experiments/simplify-table).

usage: run.py [--build DIR] [--meshes DIR] [--work DIR] [--repeat N] [--rows fandisk:80,...]
"""
import argparse, json, os, re, shutil, statistics, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, '..', '..', '..'))
DEFAULT_ROWS = ['fandisk.off:80', 'fandisk.off:90', 'fandisk.off:95', 'fandisk.off:97',
                'horse.ply:99', 'horse.ply:99.9', 'igea.ply:99', 'igea.ply:99.9']
THESIS_ARGS = ['--iterations', '3', '--exp-garland', '1', '--exp-length', '1', '--clustering', 'move']

QEC = '''<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Simplification: Quadric Edge Collapse Decimation">
  <Param type="RichInt" value="{faces}" name="TargetFaceNum"/>
  <Param type="RichFloat" value="0" name="TargetPerc"/>
  <Param type="RichFloat" value="0.3" name="QualityThr"/>
  <Param type="RichBool" value="false" name="PreserveBoundary"/>
  <Param type="RichFloat" value="1" name="BoundaryWeight"/>
  <Param type="RichBool" value="true" name="PreserveNormal"/>
  <Param type="RichBool" value="false" name="PreserveTopology"/>
  <Param type="RichBool" value="true" name="OptimalPlacement"/>
  <Param type="RichBool" value="false" name="PlanarQuadric"/>
  <Param type="RichFloat" value="0.001" name="PlanarWeight"/>
  <Param type="RichBool" value="false" name="QualityWeight"/>
  <Param type="RichBool" value="true" name="AutoClean"/>
  <Param type="RichBool" value="false" name="Selected"/>
 </filter>
</FilterScript>
'''
HAUSDORFF = '''<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Hausdorff Distance">
  <Param type="RichMesh" value="0" name="SampledMesh"/>
  <Param type="RichMesh" value="1" name="TargetMesh"/>
  <Param type="RichBool" value="false" name="SaveSample"/>
  <Param type="RichBool" value="true" name="SampleVert"/>
  <Param type="RichBool" value="false" name="SampleEdge"/>
  <Param type="RichBool" value="false" name="SampleFauxEdge"/>
  <Param type="RichBool" value="false" name="SampleFace"/>
  <Param type="RichInt" value="10000000" name="SampleNum"/>
  <Param type="RichAbsPerc" value="100" min="0" max="100" name="MaxDist"/>
 </filter>
</FilterScript>
'''


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def ensure_peers(build):
    missing = [p for p in ('meshlabserver', 'xvfb-run') if shutil.which(p) is None]
    if missing:
        log('run.py: installing meshlab and xvfb with apt-get (needed for the MeshLab peer)')
        sudo = [] if os.geteuid() == 0 else ['sudo']
        subprocess.run(sudo + ['apt-get', 'install', '-y', '-qq', 'meshlab', 'xvfb'], check=True,
                       env=dict(os.environ, DEBIAN_FRONTEND='noninteractive'), stdout=subprocess.DEVNULL)
    exe = os.path.join(build, 'bin', 'simplify-peer-openmesh')
    if not os.path.exists(exe):
        sys.exit('run.py: %s not built (run tools/setup.sh; Release build)' % exe)
    cache = os.path.join(build, 'CMakeCache.txt')
    if os.path.exists(cache) and 'CMAKE_BUILD_TYPE:STRING=Release' not in open(cache).read():
        log('run.py: warning: %s is not a Release build; the peers and timings are not comparable' % build)
    return exe


def timed(cmd, cwd=None):
    """Runs cmd; returns (stdout, stderr, wall_s, cpu_s, maxrss_kb)."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        t0 = time.monotonic()
        p = subprocess.Popen(cmd, stdout=out, stderr=err, cwd=cwd)
        _, status, ru = os.wait4(p.pid, 0)
        wall = time.monotonic() - t0
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0), err.seek(0)
        o, e = out.read().decode(errors='replace'), err.read().decode(errors='replace')
    if p.returncode != 0:
        raise RuntimeError('%s failed (%d): %s' % (' '.join(cmd), p.returncode, (e or o)[-600:]))
    return o, e, wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss


def repeat(cmd, n):
    runs = [timed(cmd) for _ in range(n)]
    walls = [r[2] for r in runs]
    i = walls.index(sorted(walls)[len(walls) // 2])
    o, e, wall, cpu, rss = runs[i]
    return o, e, {'wall_s': wall, 'cpu_s': cpu, 'maxrss_mb': max(r[4] for r in runs) / 1024.0,
                  'walls': walls}


def meshlab_hausdorff(original, simplified, tmp):
    script = os.path.join(tmp, 'h.mlx')
    with open(script, 'w') as f:
        f.write(HAUSDORFF)
    logf = os.path.join(tmp, 'h.log')
    if os.path.exists(logf):
        os.remove(logf)
    subprocess.run(['xvfb-run', '-a', 'meshlabserver', '-i', original, simplified, '-s', script, '-l', logf],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    text = open(logf, errors='replace').read() if os.path.exists(logf) else ''
    m = re.search(r'min : ([0-9.e+-]+) +max ([0-9.e+-]+) +mean : ([0-9.e+-]+) +RMS : ([0-9.e+-]+)', text)
    if not m:
        raise RuntimeError('no Hausdorff line in the MeshLab log for ' + simplified)
    return {'max': float(m.group(2)), 'mean': float(m.group(3)), 'rms': float(m.group(4))}


def check(build, original, simplified):
    o, _, _, _, _ = timed([os.path.join(build, 'bin', 'simplify-check'), '--original', original,
                           '--simplified', simplified, '--json'])
    return json.loads(o.strip().splitlines()[-1])


def default_meshes():
    for d in (os.environ.get('FIRES_SHARED_DIR'), os.path.join(ROOT, '..', 'shared'), '/work/shared'):
        if d and os.path.isdir(os.path.join(d, 'meshes')):
            return os.path.join(d, 'meshes')
    return os.path.join(ROOT, '..', 'shared', 'meshes')


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--build', default=os.path.join(ROOT, 'build'))
    ap.add_argument('--meshes', default=default_meshes())
    ap.add_argument('--work', default=None)
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--rows', default=','.join(DEFAULT_ROWS))
    ap.add_argument('--algos', default='ours,thesis,meshlab,openmesh')
    ap.add_argument('--ours-args', default='', help='extra arguments for the "ours" runs')
    args = ap.parse_args()
    build = os.path.abspath(args.build)
    meshes = os.path.abspath(args.meshes)
    if not os.path.isdir(meshes):
        sys.exit('run.py: mesh folder %s not found (set --meshes or FIRES_SHARED_DIR)' % meshes)
    simplify = os.path.join(build, 'bin', 'simplify')
    if not os.path.exists(simplify):
        sys.exit('run.py: %s not built (run tools/setup.sh)' % simplify)
    work = os.path.abspath(args.work or os.path.join(build, 'experiments', 'simplify-table'))
    os.makedirs(work, exist_ok=True)
    algos = args.algos.split(',')
    om = ensure_peers(build)
    tmp = tempfile.mkdtemp(prefix='simplify-table-')
    results = []
    try:
        for row in args.rows.split(','):
            name, pct = row.split(':')
            mesh = os.path.join(meshes, name)
            stem = os.path.splitext(name)[0] + '-' + pct
            log('== %s %s%%' % (name, pct))
            entry = {'mesh': name, 'percentage': float(pct), 'algos': {}}
            # Ours first: its face count is the target of the peers.
            out = os.path.join(work, stem + '-ours.off')
            o, e, t = repeat([simplify, '--in', mesh, '--percentage', pct, '--out', out, '--json'] +
                             args.ours_args.split(), args.repeat)
            summary = json.loads(o.strip().splitlines()[-1])
            faces = summary['faces_out']
            entry.update(edges_in=summary['edges_in'], faces_in=summary['faces_in'], target_faces=faces,
                         target_edges=summary['target_edges'])
            runs = {'ours': (out, t, summary)}
            if 'thesis' in algos:
                out = os.path.join(work, stem + '-thesis.off')
                o, e, t = repeat([simplify, '--in', mesh, '--percentage', pct, '--out', out, '--json'] + THESIS_ARGS,
                                 args.repeat)
                runs['thesis'] = (out, t, json.loads(o.strip().splitlines()[-1]))
            if 'meshlab' in algos:
                out = os.path.join(work, stem + '-meshlab.off')
                script = os.path.join(tmp, 'q.mlx')
                with open(script, 'w') as f:
                    f.write(QEC.format(faces=faces))
                o, e, t = repeat(['xvfb-run', '-a', 'meshlabserver', '-i', mesh, '-o', out, '-s', script], args.repeat)
                runs['meshlab'] = (out, t, {})
            if 'openmesh' in algos:
                out = os.path.join(work, stem + '-openmesh.off')
                o, e, t = repeat([om, mesh, out, str(faces)], args.repeat)
                runs['openmesh'] = (out, t, {})
            for algo, (out, t, summary) in runs.items():
                c = check(build, mesh, out)
                res = {'time': t, 'faces': c['faces'], 'edges': c['edges'], 'dist': c['hausdorff'],
                       'dist_backward': c['hausdorff_backward'], 'manifold': c['manifold'],
                       'flipped_faces': c['flipped_faces'], 'min_angle_deg': c['min_angle'] * 180 / 3.141592653589793,
                       'min_angle_original_deg': c['min_angle_original'] * 180 / 3.141592653589793,
                       'faces_below_1deg': c['faces_below_1deg'], 'boundary_edges': c['boundary_edges']}
                res['meshlab_hausdorff'] = meshlab_hausdorff(mesh, out, tmp)
                entry['algos'][algo] = res
                log('  %-8s faces %6d  meshlab max/mean/rms %.6f %.6f %.6f  ours %.6g %.6g %.6g  %.2f s (cpu %.2f) %.0f MB'
                    % (algo, res['faces'], res['meshlab_hausdorff']['max'], res['meshlab_hausdorff']['mean'],
                       res['meshlab_hausdorff']['rms'], res['dist']['max'], res['dist']['mean'], res['dist']['rms'],
                       t['wall_s'], t['cpu_s'], t['maxrss_mb']))
            results.append(entry)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    with open(os.path.join(work, 'results.json'), 'w') as f:
        json.dump(results, f, indent=1)
    table = render(results, algos)
    with open(os.path.join(work, 'table.md'), 'w') as f:
        f.write(table)
    print(table)


def render(results, algos):
    lines = ['| mesh | % edges | algo | faces | MeshLab Hausdorff max / mean / RMS | our --dist max / mean / RMS | '
             'wall s (cpu s) | time / faster peer | MB | manifold | flipped | min angle ° | ≤ better peer |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for r in results:
        peers = [r['algos'][a]['meshlab_hausdorff'] for a in ('meshlab', 'openmesh') if a in r['algos']]
        ptimes = [r['algos'][a]['time']['wall_s'] for a in ('meshlab', 'openmesh') if a in r['algos']]
        for a in algos:
            if a not in r['algos']:
                continue
            x = r['algos'][a]
            h, d = x['meshlab_hausdorff'], x['dist']
            verdict, ratio = '', ''
            if a in ('ours', 'thesis') and ptimes:
                ratio = '%.2f' % (x['time']['wall_s'] / min(ptimes))
            if a in ('ours', 'thesis') and peers:
                # MeshLab prints six decimals: compare ours rounded the same way.
                ok = all(round(h[k], 6) <= min(p[k] for p in peers) for k in ('max', 'mean', 'rms'))
                ok_t = x['time']['wall_s'] <= min(ptimes)
                verdict = ('metrics yes' if ok else 'metrics NO') + (', time yes' if ok_t else ', time NO')
            lines.append('| %s | %g | %s | %d | %.6f / %.6f / %.6f | %.6f / %.6f / %.6f | %.2f (%.2f) | %s | %.0f | %s | %d | %.2f | %s |' % (
                r['mesh'], r['percentage'], a, x['faces'], h['max'], h['mean'], h['rms'], d['max'], d['mean'], d['rms'],
                x['time']['wall_s'], x['time']['cpu_s'], ratio, x['time']['maxrss_mb'], 'yes' if x['manifold'] else 'NO',
                x['flipped_faces'], x['min_angle_deg'], verdict))
    return '\n'.join(lines) + '\n'


if __name__ == '__main__':
    main()
