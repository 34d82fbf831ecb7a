#!/usr/bin/env python3
"""A triangle soup with mixed winding, as STL exporters write them (BENCHMARKS.md, issue 13).

usage: mixed-winding-soup.py INPUT OUT.stl P SEED [JITTER]

Writes INPUT's triangles as ASCII STL, each facet's winding reversed ((a, b, c) -> (a, c, b))
with probability P, drawn from Python's random.Random(SEED) (so P = 0 writes the unmodified
soup). Reads OFF, OBJ (v and f lines) and ASCII STL; polygons are fan-triangulated; coordinates
are written as Python's shortest round-trip repr, so the STL reader welds exactly the vertices
the input shares. With JITTER > 0, every corner's coordinates are multiplied by 1 + JITTER u
(u uniform in [0, 1), drawn per corner after the winding draws), so no two facets share a vertex:
an unwelded soup of one-triangle charts (BENCHMARKS.md, "Packing thousands of charts")."""
import random, sys

def read(path):
    pts, faces = [], []
    if path.endswith('.off'):
        tok = open(path).read().split()
        assert tok[0] == 'OFF'
        nv, nf = int(tok[1]), int(tok[2]); i = 4
        for _ in range(nv):
            pts.append(tok[i:i+3]); i += 3
        for _ in range(nf):
            d = int(tok[i]); faces.append([int(x) for x in tok[i+1:i+1+d]]); i += 1 + d
    elif path.endswith('.obj'):
        for line in open(path):
            s = line.split()
            if not s: continue
            if s[0] == 'v': pts.append(s[1:4])
            elif s[0] == 'f': faces.append([int(c.split('/')[0]) - 1 for c in s[1:]])
    else:
        cur = []
        for line in open(path):
            s = line.split()
            if s and s[0] == 'vertex':
                cur.append(len(pts)); pts.append(s[1:4])
                if len(cur) == 3: faces.append(cur); cur = []
    return pts, faces

pts, faces = read(sys.argv[1])
p, rng = float(sys.argv[3]), random.Random(int(sys.argv[4]))
jitter = float(sys.argv[5]) if len(sys.argv) > 5 else 0.0
out = ['solid soup']
flipped = 0
for f in faces:
    for i in range(1, len(f) - 1):
        t = [f[0], f[i], f[i + 1]]
        if rng.random() < p:
            t = [t[0], t[2], t[1]]; flipped += 1
        out.append(' facet normal 0 0 0\n  outer loop')
        for v in t:
            xyz = [float(x) for x in pts[v]]
            if jitter > 0.0: xyz = [x * (1.0 + jitter * rng.random()) for x in xyz]
            out.append('   vertex ' + ' '.join(repr(x) for x in xyz))
        out.append('  endloop\n endfacet')
out.append('endsolid soup')
open(sys.argv[2], 'w').write('\n'.join(out) + '\n')
print(sys.argv[2], len(faces), 'faces,', flipped, 'facets reversed')
