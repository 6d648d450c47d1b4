#!/usr/bin/env python3
"""LM-GEO's situations solved by SolveSpace (PyPI `python-solvespace`), the
reference data of lm-geo/tests/peer_solvespace.rs.

Each situation relates entities of a placed object to entities of a fixed
reference object (lm-geo.md §2). SolveSpace has no rigid body in its
library interface, so the placed object is a rigid cloud of free 3D points:
its frame as four points O, O + L·x, O + L·y, O + L·z held by their six
distances (12 parameters − 6 = the body's 6 DOF), and every point of its
entities held by its distances to three of those four (3 − 3 = 0 DOF). The
relations become SolveSpace constraints on those points:

  plane P1 AGAINST(d) / PARALLEL-TO(d) P2: three points of P1 (p, p + s·e1,
      p + s·e2) at the signed distance d from the work plane of P2;
  line L1 ALIGNED-WITH L2: two points of L1 on the line L2;
  line L1 PARALLEL-TO L2: the line through two points of L1 parallel to L2;
  point Q1 ON Q2: the points coincide.

Point–plane distances and point–line incidences do not know which way a
normal or a direction points, so a solution may satisfy them with a normal
turned over. The relations' signs (normals opposite for AGAINST, equal for
PARALLEL-TO, directions equal) are checked on SolveSpace's answer; when one
fails, the solve is started again from the next of a fixed list of start
orientations. The first start is the identity (the placed frame on the
reference frame); the one used is recorded.

Output (`--out`, default lm-geo/tests/data/solvespace.json): per situation
the entities and relations as given, SolveSpace's result flag, its DOF
count, the placed frame in the reference frame (origin and the three axes)
for complete situations, and the start used; and the same as a table in
SOLVESPACE.md (`--md`), with `--time` SolveSpace's time to build and solve
each complete situation (median of repeated `timeit` runs, Python call
overhead included; timings go to the table only, so the data file is the
same on every run).

Usage: python solvespace_peer.py [--out PATH] [--md PATH] [--time] [--check]
(--check: exit 1 unless every complete situation's relations hold on the
peer's answer to 1e-9 mm; it always checks, --check only makes it fatal.)
"""

import argparse
import json
import math
import os
import random
import sys
import time
import timeit
from pathlib import Path

import python_solvespace as ps
from python_solvespace import ResultFlag, SolverSystem

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
L = 100.0  # [mm] lever of the frame points
S = 50.0  # [mm] spacing of the points that stand for a plane or a line


# ---- small vector helpers (no numpy needed) ----------------------------------

def add(a, b):
    return [a[i] + b[i] for i in range(3)]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def mul(a, k):
    return [a[i] * k for i in range(3)]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    return mul(a, 1.0 / norm(a))


def orthonormal_pair(u):
    """Two unit vectors orthogonal to the unit vector u and to each other."""
    seed = [1.0, 0.0, 0.0] if abs(u[0]) < 0.6 else [0.0, 1.0, 0.0]
    e1 = unit(sub(seed, mul(u, dot(u, seed))))
    return e1, cross(u, e1)


def rot_apply(r, v):
    """r: 3x3 as a list of rows."""
    return [dot(r[i], v) for i in range(3)]


def axis_angle(axis, angle):
    x, y, z = unit(axis)
    c, s = math.cos(angle), math.sin(angle)
    t = 1 - c
    return [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]


# ---- the situations ---------------------------------------------------------------

def plane(p, n):
    return {"kind": "plane", "point": p, "normal": unit(n)}


def line(p, d):
    return {"kind": "line", "point": p, "direction": unit(d)}


def point(p):
    return {"kind": "point", "point": p}


def rel(kind, placed, reference, distance=None):
    r = {"relation": kind, "placed": placed, "reference": reference}
    if distance is not None:
        r["distance"] = distance
    return r


def situations():
    """The closed-form situations of lm-geo/tests/situations.rs, with their
    under-constrained variants, the benchmark's shaft, and seeded random
    placements."""
    out = {}
    # A peg in a hole (no SYMETRIE here: SolveSpace has none, the turn about
    # the axis is a freedom for both).
    peg_axe = line([0, 0, 0], [0, 0, 1])
    peg_bas = plane([0, 0, 0], [0, 0, -1])
    trou = line([30, 40, 0], [0, 0, 1])
    fond = plane([30, 40, -20], [0, 0, 1])
    out["peg_in_hole"] = [rel("aligned", peg_axe, trou), rel("against", peg_bas, fond, 0.0)]
    out["peg_without_bottom"] = [rel("aligned", peg_axe, trou)]
    # A box against a corner of three planes turned 30° about z.
    c, s = math.cos(math.pi / 6), math.sin(math.pi / 6)
    dessous = plane([0, 0, 0], [0, 0, -1])
    gauche = plane([0, 0, 0], [-1, 0, 0])
    arriere = plane([0, 0, 0], [0, -1, 0])
    sol = plane([100, 50, 0], [0, 0, 1])
    mur_x = plane([100, 50, 0], [c, s, 0])
    mur_y = plane([100, 50, 0], [-s, c, 0])
    out["box_in_corner"] = [
        rel("against", dessous, sol, 0.0),
        rel("against", gauche, mur_x, 0.0),
        rel("against", arriere, mur_y, 0.0),
    ]
    out["box_against_one_wall"] = [
        rel("against", dessous, sol, 0.0),
        rel("against", gauche, mur_x, 0.0),
    ]
    # The thesis' grasp (ch. 5 §5.2) with examples/prise_boite's models
    # (face_1 as fitted to its mesh group: y = 10, normal +y).
    a = 6.0 * math.sqrt(2.0)
    haut = plane([0, 0, 40], [0, 0, 1])
    mors_1 = plane([-20, 0, 0], [1, 0, 0])
    mors_2 = plane([20, 0, 0], [-1, 0, 0])
    face_1 = plane([0, 10, 20], [0, 1, 0])
    r1 = plane([0, 0, 90 - a], [0, 0, -1])
    r2 = plane([20 - a, 0, 0], [1, 0, 0])
    r3 = plane([-20 - a, 0, 0], [-1, 0, 0])
    r4 = plane([0, 15, 0], [0, -1, 0])
    out["prise_boite"] = [
        rel("against", haut, r1, 50.0),
        rel("against", mors_1, r2, 0.0),
        rel("against", mors_2, r3, 0.0),
        rel("parallel_planes", face_1, r4, 25.0),
    ]
    out["prise_boite_without_face_1"] = out["prise_boite"][:3]
    # A shaft aligned with a bore at a distance, keyed.
    axe = line([0, 0, 0], [0, 0, 1])
    epaulement = plane([0, 0, 0], [0, 0, -1])
    clavette = line([5, 0, 0], [1, 0, 0])
    alesage = line([10, 0, 100], [0, 1, 0])
    face = plane([0, -20, 0], [0, 1, 0])
    rainure = line([0, 0, 0], [0, 0, -1])
    out["shaft_in_bore"] = [
        rel("aligned", axe, alesage),
        rel("against", epaulement, face, 15.0),
        rel("parallel_lines", clavette, rainure),
    ]
    out["shaft_without_key"] = out["shaft_in_bore"][:2]
    # The benchmark's shaft: the same and a redundant point.
    out["shaft_with_point"] = out["shaft_in_bore"] + [
        rel("on", point([0, 0, 0]), point([10, -5, 100])),
    ]
    out.update(random_situations())
    # A point-only placement: three points on three points.
    out["three_points"] = [
        rel("on", point([0, 0, 0]), point([10, 20, 30])),
        rel("on", point([50, 0, 0]), point([10, 70, 30])),
        rel("on", point([0, 0, 40]), point([-30, 20, 30])),
    ]
    return out


def random_situations(seed=8, count=8):
    """Complete situations that hold at a random placement T (seeded): the
    placed object's entities at random, the reference's made from them
    through T, so both solvers must find T."""
    rng = random.Random(seed)

    def rvec(r):
        return [rng.uniform(-r, r) for _ in range(3)]

    def runit():
        while True:
            v = rvec(1.0)
            if 0.1 < norm(v) <= 1.0:
                return unit(v)

    out = {}
    for k in range(count):
        rot = axis_angle(runit(), rng.uniform(-math.pi, math.pi))
        t = rvec(200.0)

        def world(p):
            return add(rot_apply(rot, p), t)

        def planes(kind, n_rel):
            rels = []
            for _ in range(n_rel):
                p1, n1 = rvec(50.0), runit()
                d = round(rng.uniform(-30.0, 30.0), 3)
                m = rot_apply(rot, n1)
                n2 = mul(m, -1.0) if kind == "against" else m
                e1, e2 = orthonormal_pair(n2)
                slide = add(mul(e1, rng.uniform(-40, 40)), mul(e2, rng.uniform(-40, 40)))
                p2 = add(sub(world(p1), mul(n2, d)), slide)
                rels.append(rel(kind, plane(p1, n1), plane(p2, n2), d))
            return rels

        def aligned():
            p1, u1 = rvec(50.0), runit()
            u2 = rot_apply(rot, u1)
            return rel("aligned", line(p1, u1), line(add(world(p1), mul(u2, rng.uniform(-40, 40))), u2))

        def parallel_lines():
            p1, u1 = rvec(50.0), runit()
            return rel("parallel_lines", line(p1, u1), line(rvec(100.0), rot_apply(rot, u1)))

        def on():
            q1 = rvec(60.0)
            return rel("on", point(q1), point(world(q1)))

        pattern = k % 4
        if pattern == 0:
            cs = planes("against", 3)
        elif pattern == 1:
            cs = [aligned()] + planes("parallel_planes", 1)
        elif pattern == 2:
            cs = [aligned(), parallel_lines()] + planes("against", 1)
        else:
            cs = [on(), on(), on()]
        out[f"random_{k}"] = cs
    return out


# ---- SolveSpace ---------------------------------------------------------------------

# Start orientations: the identity, then quarter and half turns.
STARTS = [([1, 0, 0], 0.0)] + [
    (ax, ang)
    for ang in (math.pi / 2, math.pi, -math.pi / 2)
    for ax in ([1, 0, 0], [0, 1, 0], [0, 0, 1])
]


def quaternion_of_normal(n):
    """A unit quaternion whose rotation takes z to the unit vector n."""
    e1, e2 = orthonormal_pair(n)
    return ps.make_quaternion(*e1, *e2)


class Body:
    """The placed object: a rigid cloud of free points in SolveSpace."""

    def __init__(self, sys_, start):
        self.sys = sys_
        self.start = start  # 3x3 rows: the start orientation
        base = [[0, 0, 0], [L, 0, 0], [0, L, 0], [0, 0, L]]
        self.base_local = base
        self.base = [self._free(p) for p in base]
        for i in range(4):
            for j in range(i + 1, 4):
                sys_.distance(self.base[i], self.base[j], norm(sub(base[i], base[j])))

    def _free(self, local):
        x = rot_apply(self.start, local)
        return self.sys.add_point_3d(*x)

    def attached(self, local):
        """A free point held at `local` of the body's frame."""
        if any(norm(sub(local, b)) < 1e-12 for b in self.base_local):
            return self.base[[norm(sub(local, b)) < 1e-12 for b in self.base_local].index(True)]
        p = self._free(local)
        # The three base points farthest from being coplanar with it.
        best = None
        for skip in range(4):
            tri = [k for k in range(4) if k != skip]
            a, b, c = (self.base_local[k] for k in tri)
            n = cross(sub(b, a), sub(c, a))
            h = abs(dot(sub(local, a), n)) / norm(n)
            if best is None or h > best[0]:
                best = (h, tri)
        for k in best[1]:
            self.sys.distance(p, self.base[k], norm(sub(local, self.base_local[k])))
        return p

    def frame(self):
        """(origin, [x, y, z] axes) in the reference frame."""
        pts = [list(self.sys.params(b.params)) for b in self.base]
        o = pts[0]
        x = unit(sub(pts[1], o))
        y = sub(pts[2], o)
        y = unit(sub(y, mul(x, dot(x, y))))
        return o, [x, y, cross(x, y)]


def build(constraints, start):
    sys_ = SolverSystem()
    sys_.set_group(1)
    fixed = []
    for c in constraints:
        q = c["reference"]
        if q["kind"] == "plane":
            o = sys_.add_point_3d(*q["point"])
            nm = sys_.add_normal_3d(*quaternion_of_normal(q["normal"]))
            fixed.append(sys_.add_work_plane(o, nm))
        elif c["relation"] == "parallel_lines":
            # Two fixed lines across L2's direction (see below).
            o = sys_.add_point_3d(*q["point"])
            fixed.append(
                [sys_.add_line_3d(o, sys_.add_point_3d(*add(q["point"], mul(e, S))))
                 for e in orthonormal_pair(q["direction"])]
            )
        elif q["kind"] == "line":
            a = sys_.add_point_3d(*q["point"])
            b = sys_.add_point_3d(*add(q["point"], mul(q["direction"], S)))
            fixed.append(sys_.add_line_3d(a, b))
        else:
            fixed.append(sys_.add_point_3d(*q["point"]))
    sys_.set_group(2)
    body = Body(sys_, start)
    for c, f in zip(constraints, fixed):
        p = c["placed"]
        kind = c["relation"]
        if kind in ("against", "parallel_planes"):
            e1, e2 = orthonormal_pair(p["normal"])
            for off in ([0, 0, 0], mul(e1, S), mul(e2, S)):
                x = body.attached(add(p["point"], off))
                if c["distance"] == 0.0:
                    sys_.coincident(x, f)
                else:
                    sys_.distance(x, f, c["distance"])
        elif kind == "aligned":
            for off in (0.0, S):
                sys_.coincident(body.attached(add(p["point"], mul(p["direction"], off))), f)
        elif kind == "parallel_lines":
            # SolveSpace's PARALLEL in 3D is two equations, which its
            # library cannot take (an assertion); the same two as projected
            # distances: b − a has no part along e1 or e2 ⟂ L2.
            a = body.attached(p["point"])
            b = body.attached(add(p["point"], mul(p["direction"], S)))
            for e in f:
                sys_.add_constraint(
                    ps.Constraint.PROJ_PT_DISTANCE, ps.Entity.FREE_IN_3D, 0.0, a, b, e, ps.Entity.NONE
                )
        elif kind == "on":
            sys_.coincident(body.attached(p["point"]), f)
        else:
            raise ValueError(kind)
    return sys_, body


def signs_hold(constraints, axes):
    """The relations' orientation signs on the answer (1e-6 rad); `axes`
    are the columns of R."""

    def r(v):
        return [sum(axes[k][i] * v[k] for k in range(3)) for i in range(3)]

    for c in constraints:
        p, q = c["placed"], c["reference"]
        if c["relation"] == "against":
            if norm(add(r(p["normal"]), q["normal"])) > 1e-6:
                return False
        elif c["relation"] == "parallel_planes":
            if norm(sub(r(p["normal"]), q["normal"])) > 1e-6:
                return False
        elif c["relation"] in ("aligned", "parallel_lines"):
            if norm(sub(r(p["direction"]), q["direction"])) > 1e-6:
                return False
    return True


def residual(constraints, origin, axes):
    """The largest violation [mm] of the relations on the answer."""

    def world(v):
        return add(origin, [sum(axes[k][i] * v[k] for k in range(3)) for i in range(3)])

    def r(v):
        return [sum(axes[k][i] * v[k] for k in range(3)) for i in range(3)]

    worst = 0.0
    for c in constraints:
        p, q = c["placed"], c["reference"]
        if c["relation"] in ("against", "parallel_planes"):
            e1, e2 = orthonormal_pair(p["normal"])
            for off in ([0, 0, 0], mul(e1, S), mul(e2, S)):
                x = world(add(p["point"], off))
                worst = max(worst, abs(dot(sub(x, q["point"]), q["normal"]) - c["distance"]))
        elif c["relation"] == "aligned":
            for off in (0.0, S):
                x = sub(world(add(p["point"], mul(p["direction"], off))), q["point"])
                worst = max(worst, norm(sub(x, mul(q["direction"], dot(x, q["direction"])))))
        elif c["relation"] == "parallel_lines":
            worst = max(worst, S * norm(cross(r(p["direction"]), q["direction"])))
        elif c["relation"] == "on":
            worst = max(worst, norm(sub(world(p["point"]), q["point"])))
    return worst


def solve(constraints):
    """SolveSpace's answer: the first start whose solution keeps the signs."""
    tried = []
    for k, (ax, ang) in enumerate(STARTS):
        start = axis_angle(ax, ang)
        sys_, body = build(constraints, start)
        flag = ResultFlag(sys_.solve())
        dof = sys_.dof()
        origin, axes = body.frame()
        # The library reports a rank-deficient system that Newton solved
        # (SolveSpace's REDUNDANT_OKAY) as INCONSISTENT: such an answer is
        # taken when the relations hold on it.
        res = residual(constraints, origin, axes)
        ok = flag == ResultFlag.OKAY or (flag == ResultFlag.INCONSISTENT and res < 1e-9)
        tried.append(flag.name)
        if ok and signs_hold(constraints, axes):
            return {
                "flag": flag.name,
                "dof": dof,
                "origin": origin,
                "axes": axes,
                "start": {"axis": ax, "angle": ang, "index": k},
                "residual_mm": res,
            }
    return {"flag": "NO_START_KEPT_THE_SIGNS", "tried": tried}


def time_solve(constraints, start, repeat=7, number=50):
    """Build and solve from `start` (the one whose answer was kept) [s per
    situation]."""
    start = axis_angle(start["axis"], start["angle"])

    def once():
        sys_, _ = build(constraints, start)
        sys_.solve()

    best = sorted(timeit.repeat(once, repeat=repeat, number=number))
    return best[len(best) // 2] / number


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=REPO / "lm-geo/tests/data/solvespace.json")
    ap.add_argument("--time", action="store_true", help="also time SolveSpace on the complete situations")
    ap.add_argument("--md", type=Path, default=HERE / "SOLVESPACE.md", help="the side-by-side table")
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    from importlib.metadata import version

    peer = f"python-solvespace {version('python-solvespace')}"
    cases, rows, bad = [], [], []
    for name, cs in situations().items():
        res = solve(cs)
        t = time_solve(cs, res["start"]) if args.time and res.get("dof") == 0 else None
        if res.get("dof") == 0 and res["residual_mm"] > 1e-9:
            bad.append(name)
        cases.append({"name": name, "constraints": cs, "solvespace": res})
        rows.append(
            f"| {name} | {len(cs)} | {res['flag']} | {res.get('dof', '-')} | "
            f"{res.get('residual_mm', float('nan')):.1e} | {res.get('start', {}).get('index', '-')} | "
            + (f"{t * 1e3:.2f} ms" if t is not None else "")
            + " |"
        )
    doc = {
        "generator": "benches/peers/solvespace_peer.py",
        "peer": peer,
        "lever_mm": L,
        "note": "origin and axes: the placed frame in the reference frame; "
        "dof: SolveSpace's count for the placed object (0: complete)",
        "situations": cases,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    head = [
        "# LM-GEO's situations in SolveSpace",
        "",
        f"Written by `benches/peers/solvespace_peer.py{' --time' if args.time else ''}` "
        f"(run by `run.sh`) on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {peer}, "
        f"CPython {sys.version.split()[0]}, load average {os.getloadavg()[0]:.1f}.",
        "The data (entities, relations, SolveSpace's frame and DOF count) are "
        "`lm-geo/tests/data/solvespace.json`; `lm-geo/tests/peer_solvespace.rs` solves the same "
        "situations with lm-geo and asserts the same DOF count and, for complete situations, the "
        "same frame to 1e-6 mm (origin and points 100 mm along each axis).",
        "",
        "flag: SolveSpace's result; its library reports a rank-deficient system that Newton solved "
        "as INCONSISTENT (the point-cloud formulation has more equations than DOF), taken when the "
        "relations hold on the answer (residual). start: the index of the start orientation whose "
        "answer kept the relations' signs (0: the identity). time: build the SolveSpace system from "
        "Python and solve it from that start, median of 7 x 50. lm-geo's DOF count is the same in "
        "every row (the test asserts it) and its frame is within 1e-6 mm in every complete one.",
        "",
        "| situation | relations | flag | DOF | residual [mm] | start | time |",
        "|---|---|---|---|---|---|---|",
    ]
    args.md.write_text("\n".join(head + rows) + "\n", encoding="utf-8")
    print("\n".join(rows))
    print(f"wrote {args.out} and {args.md}")
    if bad:
        print(f"relations do not hold on the peer's answer: {bad}", file=sys.stderr)
        if args.check:
            sys.exit(1)


if __name__ == "__main__":
    main()
