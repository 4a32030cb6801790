# Per query: the length of one planner (default: the `default` route) against others (ok and verified answers).
# python3 bench/taut/compare_lengths.py RUN.csv [BASE] [OTHER,OTHER]
import csv, sys, statistics as st, collections
rows = list(csv.DictReader(open(sys.argv[1])))
by = collections.defaultdict(dict)
for r in rows:
    by[(r['map'], int(r['query']))][r['planner']] = r
base = sys.argv[2] if len(sys.argv) > 2 else 'default'
others = sys.argv[3].split(',') if len(sys.argv) > 3 else ['astar+shortcut', 'theta']
permap = collections.defaultdict(lambda: collections.defaultdict(list))
worse = []
for (m, q), d in sorted(by.items()):
    if base not in d or d[base]['status'] != 'ok' or d[base]['verified'] != '1': continue
    L = float(d[base]['length_m'])
    for o in others:
        if o in d and d[o]['status'] == 'ok' and d[o]['verified'] == '1':
            Lo = float(d[o]['length_m'])
            permap[m][o].append(L / Lo)
            if L > Lo + 1e-9: worse.append((m, q, o, L, Lo))
print("map | vs | n | median | min | max | longer")
for m in permap:
    for o, v in permap[m].items():
        print(f"{m} | {o} | {len(v)} | {st.median(v):.4f} | {min(v):.4f} | {max(v):.4f} | {sum(1 for x in v if x > 1 + 1e-12)}")
allv = collections.defaultdict(list)
for m in permap:
    for o, v in permap[m].items(): allv[o] += v
for o, v in allv.items(): print(f"ALL | {o} | {len(v)} | median {st.median(v):.4f} | mean {st.mean(v):.4f} | min {min(v):.4f} | max {max(v):.4f} | longer {sum(1 for x in v if x > 1+1e-12)}")
for w in worse: print("LONGER", w)
