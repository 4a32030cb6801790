# Per map: the default route (label `default`, or BASE) against the OMPL rows of the same run.
# python3 bench/taut/vs_ompl_table.py build/taut-bench/vs_ompl.csv [BASE]
import csv, statistics as st, collections, sys
rows = list(csv.DictReader(open(sys.argv[1] if len(sys.argv) > 1 else 'build/taut-bench/vs_ompl.csv')))
base = sys.argv[2] if len(sys.argv) > 2 else 'default'
t = {}
for r in rows:
    if r['planner']==base and r['status']=='ok' and r['verified']=='1': t[(r['map'],r['query'])] = r
o = collections.defaultdict(dict)
for r in rows:
    if r['planner']!=base and r['status']=='ok' and r['verified']=='1': o[r['planner']][(r['map'],r['query'])] = r
maps = []
for k in t:
    if k[0] not in maps: maps.append(k[0])
planners = ['informedrrtstar-1s','informedrrtstar-10s','bitstar-10s']
print('| map | ' + ' | '.join(f'{p} length ratio (n) | time ratio' for p in planners) + ' |')
print('|---|' + '---:|---:|'*len(planners))
allr = collections.defaultdict(list); allt = collections.defaultdict(list)
for m in maps:
    cells=[]
    for p in planners:
        lr=[];tr=[]
        for k,r in t.items():
            if k[0]!=m or k not in o[p]: continue
            lr.append(float(r['length_m'])/float(o[p][k]['length_m'])); tr.append(float(r['time_ms'])/float(o[p][k]['time_ms']))
        allr[p]+=lr; allt[p]+=tr
        cells.append(f'{st.median(lr):.3f} ({len(lr)})' if lr else '– (0)'); cells.append(f'{st.median(tr):.2g}' if tr else '–')
    print(f'| {m} | ' + ' | '.join(cells) + ' |')
print('| all | ' + ' | '.join(f'{st.median(allr[p]):.3f} ({len(allr[p])}) | {st.median(allt[p]):.2g}' for p in planners) + ' |')
for p in planners: print(p, base, 'longer on', sum(1 for x in allr[p] if x>1+1e-9), 'of', len(allr[p]), 'max', max(allr[p]) if allr[p] else '-', 'time ratio max', max(allt[p]) if allt[p] else '-')
