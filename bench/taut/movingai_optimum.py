# Lengths of build/taut-bench/movingai3d.csv against the published optima of the .3dscen files.
import csv, statistics as st, collections, glob, os
opt = {}
for f in glob.glob(os.environ.get('MAVNAV_DATA', '../shared/data') + '/movingai3d/*.3dscen'):
    m = os.path.basename(f).split('.')[0]
    for line in open(f).read().split('\n')[2:]:
        p = line.split()
        if len(p) >= 7: opt[(m,) + tuple(round(float(x)) for x in p[:6])] = float(p[6])
rat = collections.defaultdict(list); astar_ok = 0; n = 0
for r in csv.DictReader(open('build/taut-bench/movingai3d.csv')):
    k = (r['map'],) + tuple(round(float(r[c])) for c in ('sx','sy','sz','gx','gy','gz'))
    if k not in opt or r['status'] != 'ok' or r['verified'] != '1': continue
    L = float(r['length_m'])
    rat[(r['map'], r['planner'])].append(L / opt[k])
print('| map | planner | n | median | min | max |')
for (m, p), v in rat.items():
    if p in ('astar', 'astar+taut', 'default', 'theta', 'astar+shortcut'):
        print(f'| {m} | {p} | {len(v)} | {st.median(v):.3f} | {min(v):.3f} | {max(v):.3f} |')
allv = collections.defaultdict(list)
for (m, p), v in rat.items(): allv[p] += v
for p, v in allv.items(): print(f'| all | {p} | {len(v)} | {st.median(v):.3f} | {min(v):.3f} | {max(v):.3f} |')
