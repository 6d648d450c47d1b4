#!/usr/bin/env python3
"""Writes the two meshes of examples/insertion_force (mm), so that their
numbers can be checked and changed: `python3 make_meshes.py`.

- hole_block.obj: a 50 x 50 x 30 mm block, its frame at the centre of its
  bottom face (z up), with a hole of 21.5 mm (a 16-sided polygon of apothem
  10.75 mm) from its top (z = 30) down to its floor (z = 5), chamfered at
  45 degrees over its top 6 mm (apothem 16.75 mm at z = 30). The hole makes
  the block non-convex: the file is its convex decomposition, one OBJ group
  per convex piece (the floor slab and 16 sectors of the wall), which the
  cell loader takes as the pieces of one rigid object.
- peg.obj: a 32-sided prism of radius 10 mm (the thesis' DIAMETRE 20), 50 mm
  long, its frame at the centre of its bottom face (z up).
"""
import math
import itertools

N = 16          # sides of the hole (16 convex wall pieces)
PEG_N = 32      # sides of the peg
HALF = 25.0     # half side of the block
TOP = 30.0      # block height
FLOOR = 5.0     # the hole's floor
R = 10.75       # the hole's apothem (peg radius 10: 0.75 mm clearance)
CHAMFER = 6.0   # the chamfer's width and height (45 degrees)
PEG_R = 10.0
PEG_L = 50.0


def square_at(theta):
    return HALF / max(abs(math.cos(theta)), abs(math.sin(theta)))


def write(path, groups, header):
    with open(path, "w") as f:
        f.write(header)
        base = 1
        for name, pts in groups:
            f.write(f"g {name}\n")
            for p in pts:
                f.write("v %s %s %s\n" % tuple(fmt(x) for x in p))
            for t in convex_faces(pts):
                f.write("f " + " ".join(str(base + q) for q in t) + "\n")
            base += len(pts)


def fmt(x):
    s = "%.6f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def convex_faces(pts):
    """The hull's faces as polygons, outward (each plane once)."""
    planes = []
    faces = []
    c = [sum(p[k] for p in pts) / len(pts) for k in range(3)]
    for i, j, k in itertools.combinations(range(len(pts)), 3):
        a, b, d = pts[i], pts[j], pts[k]
        u = [b[m] - a[m] for m in range(3)]
        v = [d[m] - a[m] for m in range(3)]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        ln = math.sqrt(sum(x * x for x in n))
        if ln < 1e-9:
            continue
        n = [x / ln for x in n]
        if sum(n[m] * (c[m] - a[m]) for m in range(3)) > 0:
            n = [-x for x in n]
        off = sum(n[m] * a[m] for m in range(3))
        side = [sum(n[m] * p[m] for m in range(3)) - off for p in pts]
        if any(s > 1e-7 for s in side):
            continue
        if any(abs(off - o) < 1e-7 and sum(n[m] * q[m] for m in range(3)) > 1 - 1e-9 for q, o in planes):
            continue
        planes.append((n, off))
        on = [q for q in range(len(pts)) if abs(side[q]) <= 1e-7]
        # order the face's points about their centre, counter-clockwise
        # seen from outside
        fc = [sum(pts[q][m] for q in on) / len(on) for m in range(3)]
        e1 = [pts[on[0]][m] - fc[m] for m in range(3)]
        l1 = math.sqrt(sum(x * x for x in e1))
        e1 = [x / l1 for x in e1]
        e2 = [n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2], n[0] * e1[1] - n[1] * e1[0]]
        ang = lambda q: math.atan2(sum((pts[q][m] - fc[m]) * e2[m] for m in range(3)),
                                   sum((pts[q][m] - fc[m]) * e1[m] for m in range(3)))
        faces.append(sorted(on, key=ang))
    return faces


def block():
    groups = [("floor", [(x, y, z) for z in (0.0, FLOOR) for x in (-HALF, HALF) for y in (-HALF, HALF)])]
    w = math.pi / N
    for k in range(N):
        t0, t1 = 2 * w * k, 2 * w * (k + 1)
        pts = []
        for t in (t0, t1):
            ci, si = math.cos(t), math.sin(t)
            inner = R / math.cos(w)
            top = (R + CHAMFER) / math.cos(w)
            out = square_at(t)
            pts += [
                (inner * ci, inner * si, FLOOR),
                (inner * ci, inner * si, TOP - CHAMFER),
                (top * ci, top * si, TOP),
                (out * ci, out * si, FLOOR),
                (out * ci, out * si, TOP),
            ]
        groups.append((f"wall{k + 1:02}", pts))
    write("hole_block.obj", groups, HEADER_BLOCK)


def peg():
    pts = []
    for z in (0.0, PEG_L):
        for k in range(PEG_N):
            t = 2 * math.pi * k / PEG_N
            pts.append((PEG_R * math.cos(t), PEG_R * math.sin(t), z))
    write("peg.obj", [("peg", pts)], HEADER_PEG)


HEADER_BLOCK = """# The hole block of examples/insertion_force [mm], written by make_meshes.py:
# 50 x 50 x 30, its frame at the centre of its bottom face (z up); a hole of
# apothem 10.75 (16 sides) from the top (z = 30) to its floor (z = 5),
# chamfered at 45 degrees over its top 6 mm. One group per convex piece:
# the floor slab, then the 16 sectors of the wall (the cell takes each
# group's convex hull, the pieces of one rigid object).
"""
HEADER_PEG = """# The peg of examples/insertion_force [mm], written by make_meshes.py: a
# 32-sided prism of radius 10 (diameter 20), 50 long, its frame at the
# centre of its bottom face (z up).
"""

block()
peg()
