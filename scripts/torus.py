#!/usr/bin/env python3
"""A torus as a regular grid of triangles, the scaling input of BENCHMARKS.md (issue 11).

usage: torus.py OUT.obj [U V]

U x V quads (default 1000 x 500, 1,000,000 triangles), each split along one diagonal, on the
torus of radii 1 and 0.4; OBJ with 6 significant digits."""
import math, sys

def main():
    if len(sys.argv) not in (2, 4):
        sys.exit(__doc__)
    path = sys.argv[1]
    nu, nv = (int(sys.argv[2]), int(sys.argv[3])) if len(sys.argv) == 4 else (1000, 500)
    if nu < 3 or nv < 3:
        sys.exit('torus.py: U and V must be at least 3')
    big, small = 1.0, 0.4
    with open(path, 'w') as out:
        for i in range(nu):
            a = 2.0 * math.pi * i / nu
            for j in range(nv):
                b = 2.0 * math.pi * j / nv
                r = big + small * math.cos(b)
                out.write('v %.6g %.6g %.6g\n' % (r * math.cos(a), r * math.sin(a), small * math.sin(b)))
        for i in range(nu):
            for j in range(nv):
                p = i * nv + j + 1
                q = ((i + 1) % nu) * nv + j + 1
                p1 = i * nv + (j + 1) % nv + 1
                q1 = ((i + 1) % nu) * nv + (j + 1) % nv + 1
                out.write('f %d %d %d\nf %d %d %d\n' % (p, q, q1, p, q1, p1))

main()
