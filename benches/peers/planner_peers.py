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

With --timings it writes nothing of the above and times instead, in one script and in
alternation (the machine is shared, so loads change from one minute to the next): a whole
lmtraj run (target/release/examples/planner_cpu, built by cargo) on the 1,000-row twins of
the peers paths, TOPP-RA on the same paths (N = 1000), and TOPP-RA on the issue's anchor
(timings.py's 3-axis `topp_line` / `topp_circle`, compute_parameterization). Each is timed in
wall time and in CPU time (ours: the thread's; TOPP-RA: the process's, so any helper thread
of numpy counts against it); medians of ROUNDS alternations, written to
benches/peers/planner_timings.json.

Usage: benches/peers/.venv/bin/python benches/peers/planner_peers.py [--no-write]
       benches/peers/.venv/bin/python benches/peers/planner_peers.py --timings [ROUNDS]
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


class CartesianPath:
    """p(s) of a ProjectedPath in x, y, z, in metres (the conic constraint needs the
    norms, not projections; and TOPP-RA's ECOS wrapper caps s'^2 at ECOS_MAXX = 1000,
    which mm/s would exceed)."""

    dof = 3

    def __init__(self, kind: str, params):
        self.inner = ProjectedPath(kind, params, 1)
        self.L = self.inner.L * 1e-3

    def __call__(self, s, order=0):
        s = np.atleast_1d(np.asarray(s, float)) * 1e3
        return self.inner.cart(s, order) * 1e-3 ** (1 - order)

    @property
    def path_interval(self):
        return np.array([0.0, self.L])


def norm_limits(vmax: float, amax: float):
    """TOPP-RA's canonical conic constraint for the norm limits, at each grid point:
    |p'(s)|^2 x <= VMAX^2 (a cone with P = 0, i.e. linear) and
    ||p'(s) u + p''(s) x||_2 <= AMAX (ECOS second-order cone), u = s'', x = s'^2."""
    from toppra.constraint.conic_constraint import ConicConstraint

    class NormLimits(ConicConstraint):
        def __init__(self):
            super().__init__()
            self.dof = 3

        def compute_constraint_params(self, path, gridpoints):
            n = len(gridpoints)
            d1, d2 = path(gridpoints, 1), path(gridpoints, 2)
            a = np.zeros((n, 2))
            b = np.zeros((n, 2))
            c = np.zeros((n, 2))
            P = np.zeros((n, 2, 3, 3))
            b[:, 0] = np.sum(d1 * d1, axis=1)
            c[:, 0] = -vmax * vmax
            c[:, 1] = -amax
            # ||P^T [u, x, 1]|| = ||d1 u + d2 x||: P^T has the columns d1, d2, 0
            P[:, 1, 0, :] = d1
            P[:, 1, 1, :] = d2
            return a, b, c, P, None, None

    return NormLimits()


def toppra_conic_case(kind, params, vmax, amax):
    """TOPP-RA with the norm limits as its conic constraint (ECOS): the exact problem,
    collocated at the grid points. Duration only (ECOS per stage is slow)."""
    import toppra as ta
    import toppra.algorithm as algo

    import toppra.solverwrapper.ecos_solverwrapper as ew

    ta.setup_logging("WARNING")
    # toppra 0.6.10 reports ECOS unavailable whatever is installed ("ecos solver is
    # currently failing"); its wrapper is used as it is, and the results are checked
    # (the line against its closed form, in main).
    ew.check_solver_availability = lambda name: name == "ecos"
    path = CartesianPath(kind, params)
    grid = np.linspace(0.0, path.L, TOPP_GRID)
    inst = algo.TOPPRA([norm_limits(vmax * 1e-3, amax * 1e-3)], path, gridpoints=grid, solver_wrapper="ecos",
                       parametrizer="ParametrizeConstAccel")
    traj = inst.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise RuntimeError(f"TOPP-RA (conic) found no parametrisation of {kind} {params}")
    return float(traj.duration)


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


def topp_solvers():
    """(name, solve) for every TOPP-RA timing: the twins of our cases, then the anchor."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as con

    from topp_paths import TOPP_AMAX, TOPP_VMAX, paths

    ta.setup_logging("WARNING")
    out = []
    for name, kind, params, vmax, amax in TOPP_CASES[:2]:
        path = ProjectedPath(kind, params, K_DIRECTIONS)
        ones = np.ones(path.dof)
        vlim = np.stack([-vmax * ones, vmax * ones], axis=1)
        alim = np.stack([-amax * ones, amax * ones], axis=1)
        grid = np.linspace(0.0, path.L, TOPP_GRID)

        def solve(path=path, vlim=vlim, alim=alim, grid=grid):
            inst = algo.TOPPRA(
                [con.JointVelocityConstraint(vlim), con.JointAccelerationConstraint(alim)],
                path,
                gridpoints=grid,
                parametrizer="ParametrizeConstAccel",
            )
            return inst.compute_trajectory(0.0, 0.0)

        out.append((f"toppra_{name}", solve))
    vlim = np.stack([-TOPP_VMAX, TOPP_VMAX], axis=1)
    alim = np.stack([-TOPP_AMAX, TOPP_AMAX], axis=1)
    for name, path in paths():
        grid = np.linspace(0.0, path.L, TOPP_GRID)

        def solve(path=path, grid=grid):
            inst = algo.TOPPRA(
                [con.JointVelocityConstraint(vlim), con.JointAccelerationConstraint(alim)],
                path,
                gridpoints=grid,
                parametrizer="ParametrizeConstAccel",
            )
            return inst.compute_parameterization(0.0, 0.0)

        out.append((f"anchor_topp_{name}", solve))
    return out


def time_once(fn, number: int):
    """(wall, CPU) seconds per call of fn over `number` calls."""
    import time

    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(number):
        fn()
    return (time.perf_counter() - w0) / number, (time.process_time() - c0) / number


def timings(rounds: int) -> int:
    import os
    import subprocess
    import time

    exe = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "examples" / "planner_cpu"
    if not exe.exists():
        print(f"build it first: cargo build --release -p lm-benches --example planner_cpu ({exe})")
        return 1
    solvers = topp_solvers()
    for _, fn in solvers:
        fn()  # warm up (imports, caches)
    samples: dict[str, dict[str, list[float]]] = {}
    load = [os.getloadavg()[0]]
    for r in range(rounds):
        ours = subprocess.run([str(exe), "60"], capture_output=True, text=True, check=True).stdout
        for line in ours.splitlines():
            d = json.loads(line)
            e = samples.setdefault(f"lmtraj_{d['name']}", {"wall": [], "cpu": []})
            e["wall"].append(d["wall_median_s"])
            e["cpu"].append(d["cpu_median_s"])
        for name, fn in solvers:
            w, c = time_once(fn, 5)
            e = samples.setdefault(name, {"wall": [], "cpu": []})
            e["wall"].append(w)
            e["cpu"].append(c)
        load.append(os.getloadavg()[0])
        print(f"  round {r + 1}/{rounds} done, load {load[-1]:.2f}", flush=True)
    res = {k: {"wall_median_s": statistics.median(v["wall"]), "cpu_median_s": statistics.median(v["cpu"]),
               "cpu_min_s": min(v["cpu"]), "rounds": len(v["cpu"])} for k, v in samples.items()}
    for k, v in res.items():
        print(f"  {k:26s} wall {v['wall_median_s'] * 1e3:8.3f} ms   CPU {v['cpu_median_s'] * 1e3:8.3f} ms (min {v['cpu_min_s'] * 1e3:.3f})")
    pairs = [("lmtraj_line_x", "toppra_line_x"), ("lmtraj_circle_r100", "toppra_circle_r100"),
             ("lmtraj_line_x", "anchor_topp_line"), ("lmtraj_circle_r100", "anchor_topp_circle")]
    ratios = {}
    for a, b in pairs:
        if a in res and b in res:
            ratios[f"{a} / {b}"] = {"cpu": res[a]["cpu_median_s"] / res[b]["cpu_median_s"],
                                    "wall": res[a]["wall_median_s"] / res[b]["wall_median_s"]}
            print(f"  {a} / {b}: CPU {ratios[f'{a} / {b}']['cpu']:.3f}, wall {ratios[f'{a} / {b}']['wall']:.3f}")
    from importlib.metadata import version

    doc = {"generator": "benches/peers/planner_peers.py --timings",
           "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
           "load_average": [min(load), max(load)], "rounds": rounds,
           "versions": {"numpy": np.__version__, "toppra": version("toppra")},
           "results": res, "ratios": ratios}
    (HERE / "planner_timings.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {(HERE / 'planner_timings.json').relative_to(ROOT)}")
    return 0


def main() -> int:
    if "--timings" in sys.argv:
        rest = sys.argv[sys.argv.index("--timings") + 1:]
        return timings(int(rest[0]) if rest else 15)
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
        dc = toppra_conic_case(kind, params, vmax, amax)
        topp.append({"name": name, "kind": kind, "params": list(params), "vmax": vmax, "amax": amax,
                     "gridpoints": TOPP_GRID, "directions": 1 if kind == "line" else K_DIRECTIONS,
                     "duration_s": d, "duration_conic_s": dc,
                     "compute_median_s": med, "compute_min_s": mn})
        print(f"  toppra {name:18s} T = {d:.6f} s (conic {dc:.6f} s), compute {med * 1e3:.2f} ms (min {mn * 1e3:.2f} ms)")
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
