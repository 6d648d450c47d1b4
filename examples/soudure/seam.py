#!/usr/bin/env python3
"""Writes seam.traj: the point of the seam that camera 1 of cell.toml sees.

The seam lies at z = 150 mm from x = 250 to x = 570 mm, waving about
y = 300 mm: y = 300 + 10 sin(pi (x - 250) / 160). Its frame: z along the
seam (the direction of welding), y up, x = y cross z. The point moves along
it at 40 mm/s (arc length) from T0 to its end; before T0 it waits at the
start. Sample 0 (t = 0) is STATION, as every table's: the sensor sees no
seam (VISION(1) is the identity) until the table's first period, and again
after the seam's end.

A .traj row is the pose of sample k relative to sample k-1 (translation in
the frame of k-1, rotation vector) and the velocity of sample k in its own
frame (lmtraj.md section 2). Run: python3 seam.py > seam.traj
"""
import math

PERIOD = 0.005
T0 = 0.62         # s: the seam starts moving (the torch is at its start at 0.620 s)
SPEED = 40.0      # mm/s along the seam
X0, X1, Y0, Z = 250.0, 570.0, 300.0, 150.0
AMP, HALF = 10.0, 160.0


def point(x):
    y = Y0 + AMP * math.sin(math.pi * (x - X0) / HALF)
    slope = AMP * math.pi / HALF * math.cos(math.pi * (x - X0) / HALF)
    return (x, y, Z), math.atan(slope)


def rot(h):
    """Columns x, y, z of the seam frame at heading h."""
    z = (math.cos(h), math.sin(h), 0.0)
    y = (0.0, 0.0, 1.0)
    x = (-math.sin(h), math.cos(h), 0.0)
    return [[x[i], y[i], z[i]] for i in range(3)]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def tr(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def rotvec(r):
    c = max(-1.0, min(1.0, (r[0][0] + r[1][1] + r[2][2] - 1) / 2))
    ang = math.acos(c)
    if ang < 1e-12:
        return (0.0, 0.0, 0.0)
    s = 2 * math.sin(ang)
    if abs(s) < 1e-9:
        raise ValueError("half a turn")
    return tuple(ang * v / s for v in (r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]))


# the seam by arc length, finely
xs = [X0 + (X1 - X0) * i / 20000 for i in range(20001)]
arc = [0.0]
for a, b in zip(xs, xs[1:]):
    arc.append(arc[-1] + math.dist(point(a)[0], point(b)[0]))
length = arc[-1]


def at_arc(s):
    s = max(0.0, min(length, s))
    lo, hi = 0, len(arc) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if arc[mid] <= s else (lo, mid)
    f = (s - arc[lo]) / (arc[hi] - arc[lo])
    return point(xs[lo] + f * (xs[hi] - xs[lo]))


identity = ((0.0, 0.0, 0.0), [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]], (0.0, 0.0, 0.0))
poses = [identity]
t_end = T0 + length / SPEED
k = 1
while True:
    t = k * PERIOD
    if t > t_end and k % 4 == 2:
        # no seam seen from here on; the step from the seam's end to the
        # identity (one period, linear) falls between two reads of the
        # program's loop (every 20 ms, 0.04 ms past a multiple of 20 ms):
        # from 5 to 10 ms past one
        poses.append(identity)
        break
    s = SPEED * max(0.0, t - T0)
    p, h = at_arc(s)
    moving = T0 < t <= t_end
    v = SPEED if moving else 0.0
    poses.append((p, rot(h), (0.0, 0.0, v)))  # velocity along the frame's z
    k += 1

rows = []
for (pa, ra, _), (pb, rb, vb) in zip(poses, poses[1:]):
    d = [pb[i] - pa[i] for i in range(3)]
    rat = tr(ra)
    dl = [sum(rat[i][j] * d[j] for j in range(3)) for i in range(3)]
    rv = rotvec(mul(rat, rb))
    rows.append(dl + list(rv) + list(vb) + [0.0, 0.0, 0.0])

print("LMTRAJ 1")
print("NOM soudure")
print(f"PERIODE {PERIOD}")
print(f"POINTS {len(rows)}")
print(f"DUREE {len(rows) * PERIOD:.2f}")
print("# dx dy dz rx ry rz vx vy vz wx wy wz")
for r in rows:
    print(" ".join(repr(x) if x != 0 else "0" for x in r))
