#!/usr/bin/env python3
"""Interim measurement until `graspflow eval` (issue 5): mode accuracy and grasp
error of a result stream against a recording's groundtruth.jsonl.

    python3 scripts/grasp_error.py RESULTS.jsonl SEQ/groundtruth.jsonl

Each ground-truth object is matched to the estimated object with the nearest
centroid (within 5 cm); the grasp error is the larger of the two point
distances, for the better of the two pairings. Prints median and p95 in mm.
"""
import json, sys, math
res=[json.loads(l) for l in open(sys.argv[1])]
gt=[json.loads(l) for l in open(sys.argv[2])]
errs=[]; modes_ok=0
for r,g in zip(res,gt):
    modes_ok += r['mode']==g['mode']
    for go in g['objects']:
        best=None
        for o in r['objects']:
            d=math.dist(o['centroid'], go['centroid'])
            if best is None or d<best[0]: best=(d,o)
        if best is None or best[0]>0.05: continue
        o=best[1]; a,b=o['grasp']; A,B=go['grasp']
        e=min(max(math.dist(a,A),math.dist(b,B)), max(math.dist(a,B),math.dist(b,A)))
        errs.append(e*1000)
errs.sort()
print(sys.argv[1].split('/')[-1], 'mode acc %.3f'%(modes_ok/len(res)), 'matched', len(errs), 'grasp err mm median %.1f p95 %.1f'%(errs[len(errs)//2], errs[int(0.95*len(errs))]) if errs else '')
