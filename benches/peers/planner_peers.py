"""Reference data and peer timings for lmtraj (planner/, BENCHMARKS.md "Planner").

Writes planner/tests/data/planner_reference.json with
- "circles": rest-to-rest durations of full circles (radius R, wanted speed V, norm limits
  |v| <= VMAX and |a| <= AMAX with a = tangential and normal together), from an independent
  fine-grid phase-plane integration in numpy (RK4 on b = sdot^2, 400 001 points);
- "toppra": TOPP-RA (PyPI toppra) durations and compute times on the same paths as
  planner/tests/data/peers/*.lmt with the same limits. TOPP-RA bounds each coordinate of
  a path q(s), so the norm limits are given to it as box limits on the projections n_k . p(s)
  onto K directions of the plane of motion: a regular 2K-gon around the disc |x| <= L (a
  little larger than the disc, by 1/cos(pi/2K), so TOPP-RA may be slightly faster than the
  exact norm limit allows). On the line along x the box and the norm coincide (K = 1).

Usage: benches/peers/.venv/bin/python benches/peers/planner_peers.py [--no-write]
"""

from __future__ import annotations

import json
import math
import platform
import statistics
import sys
import timeit
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
OUT = ROOT / "planner" / "tests" / "data" / "planner_reference.json"

# (name, radius [mm], V [mm/s], VMAX [mm/s], AMAX [mm/s^2])
CIRCLES = [
    ("circle_fast", 100.0, 600.0, 1000.0, 2000.0),  # V above sqrt(A R) = 447.2
    ("circle_slow", 100.0, 300.0, 1000.0, 2000.0),  # V below it: V followed between start and stop
    ("circle_small", 20.0, 500.0, 400.0, 5000.0),  # sqrt(A R) = 316.2 < VMAX
]

K_DIRECTIONS = 32
TOPP_GRID = 1000
# (name, kind, parameters, VMAX, AMAX); each has a twin planner/tests/data/peers/NAME.lmt
TOPP_CASES = [
    ("line_x", "line", (500.0,), 300.0, 2000.0),
    ("circle_r100", "circle", (100.0,), 300.0, 2000.0),
    ("circle_r100_slow", "circle", (100.0,), 200.0, 2000.0),
]


def circle_time(r: float, v: float, vmax: float, amax: float, n: int = 400001) -> float:
    """Full circle from rest to rest: b' = 2 s'' with |s''|^2 + (b/r)^2 <= amax^2 and
    b <= min(v, vmax)^2, b <= amax r. Forward and backward RK4 sweeps, lower envelope."""
    length = 2.0 * math.pi * r
    s = np.linspace(0.0, length, n)
    h = s[1] - s[0]
    cap = min(v * v, vmax * vmax, amax * r)

    def f(b):
        return 2.0 * math.sqrt(max(amax * amax - (b / r) ** 2, 0.0))

    fwd = np.empty(n)
    fwd[0] = 0.0
    for i in range(n - 1):
        b = fwd[i]
        if b >= cap:
            fwd[i + 1] = cap
            continue
        k1 = f(b)
        k2 = f(min(b + 0.5 * h * k1, cap))
        k3 = f(min(b + 0.5 * h * k2, cap))
        k4 = f(min(b + h * k3, cap))
        fwd[i + 1] = min(cap, b + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4))
    # the circle is symmetric: the backward sweep is the forward one reversed
    b = np.minimum(fwd, fwd[::-1])
    sd = np.sqrt(b)
    return float(np.sum(2.0 * h / (sd[1:] + sd[:-1])))


class ProjectedPath:
    """q_k(s) = n_k . p(s) for K unit directions n_k in the x-y plane; s = arc length."""

    def __init__(self, kind: str, params, k: int):
        self.kind = kind
        if kind == "line":
            (self.L,) = params
            self.dirs = np.array([[1.0, 0.0, 0.0]])
        else:
            (self.r,) = params
            self.L = 2.0 * math.pi * self.r
            ang = np.pi * np.arange(k) / k
            self.dirs = np.stack([np.cos(ang), np.sin(ang), np.zeros(k)], axis=1)
        self.dof = len(self.dirs)

    def cart(self, s, order):
        s = np.atleast_1d(np.asarray(s, float))
        if self.kind == "line":
            z = np.zeros_like(s)
            if order == 0:
                return np.stack([s, z, z], axis=1)
            if order == 1:
                return np.stack([np.ones_like(s), z, z], axis=1)
            return np.stack([z, z, z], axis=1)
        th = s / self.r
        c, si, z = np.cos(th), np.sin(th), np.zeros_like(s)
        if order == 0:
            return np.stack([self.r * c, self.r * si, z], axis=1)
        if order == 1:
            return np.stack([-si, c, z], axis=1)
        return np.stack([-c / self.r, -si / self.r, z], axis=1)

    def __call__(self, s, order=0):
        return self.cart(s, order) @ self.dirs.T

    @property
    def path_interval(self):
        return np.array([0.0, self.L])


def toppra_case(kind, params, vmax, amax):
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as con

    ta.setup_logging("WARNING")
    path = ProjectedPath(kind, params, K_DIRECTIONS)
    ones = np.ones(path.dof)
    vlim = np.stack([-vmax * ones, vmax * ones], axis=1)
    alim = np.stack([-amax * ones, amax * ones], axis=1)
    grid = np.linspace(0.0, path.L, TOPP_GRID)

    def solve():
        inst = algo.TOPPRA(
            [con.JointVelocityConstraint(vlim), con.JointAccelerationConstraint(alim)],
            path,
            gridpoints=grid,
            parametrizer="ParametrizeConstAccel",
        )
        return inst, inst.compute_trajectory(0.0, 0.0)

    inst, traj = solve()
    if traj is None:
        raise RuntimeError(f"TOPP-RA found no parametrisation of {kind} {params}")
    t = timeit.Timer(lambda: solve())
    number, _ = t.autorange()
    runs = [x / number for x in t.repeat(repeat=5, number=number)]
    return float(traj.duration), statistics.median(runs), min(runs)


def main() -> int:
    write = "--no-write" not in sys.argv
    circles = []
    for name, r, v, vmax, amax in CIRCLES:
        t = circle_time(r, v, vmax, amax)
        # a coarser grid tells how converged the reference is
        t_half = circle_time(r, v, vmax, amax, n=200001)
        circles.append({"name": name, "radius": r, "v": v, "vmax": vmax, "amax": amax,
                        "duration_s": t, "grid_change": abs(t - t_half) / t})
        print(f"  {name:18s} T = {t:.6f} s (grid change {abs(t - t_half) / t:.1e})")
    topp = []
    for name, kind, params, vmax, amax in TOPP_CASES:
        d, med, mn = toppra_case(kind, params, vmax, amax)
        topp.append({"name": name, "kind": kind, "params": list(params), "vmax": vmax, "amax": amax,
                     "gridpoints": TOPP_GRID, "directions": 1 if kind == "line" else K_DIRECTIONS,
                     "duration_s": d, "compute_median_s": med, "compute_min_s": mn})
        print(f"  toppra {name:18s} T = {d:.6f} s, compute {med * 1e3:.2f} ms (min {mn * 1e3:.2f} ms)")
    if write:
        from importlib.metadata import version

        OUT.parent.mkdir(parents=True, exist_ok=True)
        doc = {
            "generator": "benches/peers/planner_peers.py",
            "machine": f"{platform.machine()} {platform.python_version()}",
            "versions": {"numpy": np.__version__, "toppra": version("toppra")},
            "circles": circles,
            "toppra": topp,
        }
        OUT.write_text(json.dumps(doc, indent=1) + "\n")
        print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
