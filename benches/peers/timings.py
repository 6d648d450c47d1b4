#!/usr/bin/env python3
"""Times the peer tools on the inputs our criterion benches use; prints a table and
writes it to benches/peers/RESULTS.md (and results.json for run.sh).

Inputs are the committed reference files in runtime/tests/data/ (so the Rust benches can
read exactly the same ones) plus the two TOPP-RA paths defined below. Each figure is
timeit: the per-call time of `number` calls (chosen by Timer.autorange, >= 0.2 s per
repeat), repeated REPEATS times; the table gives the median and the minimum of the
repeats. A call cycles through the input rows, so the figure is the mean over the rows.
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import json
import math
import os
import platform
import statistics
import sys
import timeit
import warnings
from pathlib import Path

import numpy as np

from topp_paths import TOPP_AMAX, TOPP_CIRCLE, TOPP_GRID, TOPP_LINE, TOPP_VMAX, line_min_time, paths

warnings.filterwarnings("ignore")

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
DATA = REPO / "runtime" / "tests" / "data"
REPEATS = 7
# The machine is shared with concurrent cargo builds; the load average says how much.
LOAD_AT_START = os.getloadavg()[0] if hasattr(os, "getloadavg") else None

results: list[dict] = []


def read_csv(name: str) -> list[dict[str, float]]:
    with open(DATA / name, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def timed(key: str, tool: str, what: str, inputs: str, fn, n_inputs: int, note: str = "") -> None:
    """Time fn() (which handles one input per call, cycling) and record the result."""
    t = timeit.Timer(fn)
    number, _ = t.autorange()
    # autorange returns after >= 0.2 s; keep whole cycles over the inputs
    number = max(n_inputs, int(math.ceil(number / n_inputs)) * n_inputs)
    runs = [x / number for x in t.repeat(repeat=REPEATS, number=number)]
    r = {
        "key": key,
        "tool": tool,
        "what": what,
        "inputs": inputs,
        "median_s": statistics.median(runs),
        "min_s": min(runs),
        "number": number,
        "repeats": REPEATS,
        "note": note,
    }
    results.append(r)
    print(f"  {key:14s} {tool:22s} {what:38s} {fmt(r['median_s']):>10s}", flush=True)


def fmt(s: float) -> str:
    if s < 1e-3:
        return f"{s * 1e6:.2f} µs"
    if s < 1:
        return f"{s * 1e3:.3f} ms"
    return f"{s:.3f} s"


def cycler(items):
    state = {"i": 0}
    n = len(items)

    def nxt():
        i = state["i"]
        state["i"] = (i + 1) % n
        return items[i]

    return nxt


# --------------------------------------------------------------------------------------


def ik_success(sol) -> bool:
    """Older toolbox releases return (q, success, ...) from ik_LM, newer an IKSolution."""
    return bool(sol[1]) if isinstance(sol, tuple) else bool(sol.success)


def bench_puma_kinematics() -> None:
    import roboticstoolbox as rtb

    p = rtb.models.DH.Puma560()
    ets = p.ets()
    rows = read_csv("puma560_fk.csv")
    qs = [np.array([r[f"q{i}"] for i in range(1, 7)]) for r in rows]
    inputs = "50 q of puma560_fk.csv"
    nq = cycler(qs)
    timed("fk", "roboticstoolbox", "Puma560 DHRobot.fkine (Python, SE3)", inputs, lambda: p.fkine(nq()), len(qs))
    nq2 = cycler(qs)
    timed("fk", "roboticstoolbox", "Puma560 ETS.eval (C fknm, ndarray)", inputs, lambda: ets.eval(nq2()), len(qs))

    # IK: target = the row's pose; warm start = row's q + 0.1 rad on every joint (the case of
    # interpolating a path, each step starting from the previous solution); cold = from qz.
    targets = [ets.eval(q) for q in qs]
    warm = [(T, q + 0.1) for T, q in zip(targets, qs)]
    cold = [(T, np.zeros(6)) for T in targets]
    for label, cases in (("warm q+0.1", warm), ("cold q0=0", cold)):
        ok_fast = sum(ik_success(ets.ik_LM(T, q0=q0)) for T, q0 in cases)
        ok_py = sum(ik_success(p.ikine_LM(T, q0=q0)) for T, q0 in cases)
        nc = cycler(cases)

        def fast():
            T, q0 = nc()
            return ets.ik_LM(T, q0=q0)

        timed("ik", "roboticstoolbox", f"Puma560 ETS.ik_LM (C++) {label}", f"50 poses of puma560_fk.csv, {label}", fast, len(cases), f"success {ok_fast}/50")
        nc2 = cycler(cases)

        def slow():
            T, q0 = nc2()
            return p.ikine_LM(T, q0=q0)

        timed("ik", "roboticstoolbox", f"Puma560 ikine_LM (Python) {label}", f"50 poses of puma560_fk.csv, {label}", slow, len(cases), f"success {ok_py}/50")


def bench_dynamics() -> None:
    import pinocchio as pin
    import roboticstoolbox as rtb

    rows = read_csv("puma560_rnea.csv" if (DATA / "puma560_rnea.csv").exists() else "puma560_rne_toolbox.csv")
    ins = [tuple(np.array([r[f"{k}{i}"] for i in range(1, 7)]) for k in ("q", "qd", "qdd")) for r in rows]
    inputs = "30 (q,qd,qdd) of puma560_rnea.csv"
    urdf = None
    for c in (REPO / "models" / "puma560" / "puma560.urdf", Path("/work/wt-robot/models/puma560/puma560.urdf")):
        if c.is_file():
            urdf = c
            break
    if urdf is not None:
        model = pin.buildModelFromUrdf(str(urdf))
        data = model.createData()
        nc = cycler(ins)

        def rnea():
            q, qd, qdd = nc()
            return pin.rnea(model, data, q, qd, qdd)

        timed("rnea", "pinocchio", "Puma560 URDF pin.rnea", inputs, rnea, len(ins))
    p = rtb.models.DH.Puma560().nofriction(coulomb=True, viscous=True)
    for link in p.links:
        link.Jm = 0.0
    nc2 = cycler(ins)

    def rne():
        q, qd, qdd = nc2()
        return p.rne(q, qd, qdd)

    timed("rnea", "roboticstoolbox", "Puma560 DHRobot.rne (C frne)", inputs, rne, len(ins))


def bench_ruckig() -> None:
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    rows = read_csv("ruckig_free_moves.csv")
    cases: dict[int, list] = {}
    for r in rows:
        if int(r["dof"]) == 6:
            cases.setdefault(int(r["case"]), []).append(r)
    otg = Ruckig(6)
    traj = Trajectory(6)
    prepared = {}
    for jerk_label, jerk in (("jerk=inf", math.inf), ("jerk=10*amax", None)):
        inps = []
        for axes in cases.values():
            inp = InputParameter(6)
            inp.current_position = [a["p0"] for a in axes]
            inp.current_velocity = [a["v0"] for a in axes]
            inp.current_acceleration = [0.0] * 6
            inp.target_position = [a["p1"] for a in axes]
            inp.target_velocity = [a["v1"] for a in axes]
            inp.target_acceleration = [0.0] * 6
            inp.max_velocity = [a["vmax"] for a in axes]
            inp.max_acceleration = [a["amax"] for a in axes]
            inp.max_jerk = [math.inf] * 6 if jerk is not None else [10 * a["amax"] for a in axes]
            inps.append(inp)
        prepared[jerk_label] = inps
    for jerk_label, inps in prepared.items():
        ok = sum(otg.calculate(inp, traj) in (Result.Working, Result.Finished) for inp in inps)
        nc = cycler(inps)
        timed(
            "otg",
            "ruckig",
            f"6-DOF Ruckig.calculate {jerk_label}",
            f"{len(inps)} 6-axis cases of ruckig_free_moves.csv",
            lambda: otg.calculate(nc(), traj),
            len(inps),
            f"result Working {ok}/{len(inps)}",
        )


def bench_toppra() -> list[dict]:
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as con

    ta.setup_logging("WARNING")
    vlim = np.stack([-TOPP_VMAX, TOPP_VMAX], axis=1)
    alim = np.stack([-TOPP_AMAX, TOPP_AMAX], axis=1)
    summary = []
    for name, path in paths():
        grid = np.linspace(0.0, path.L, TOPP_GRID)

        def solve():
            inst = algo.TOPPRA(
                [con.JointVelocityConstraint(vlim), con.JointAccelerationConstraint(alim)],
                path,
                gridpoints=grid,
                parametrizer="ParametrizeConstAccel",
            )
            return inst, inst.compute_parameterization(0.0, 0.0)

        inst, params = solve()
        if params[1] is None:
            raise RuntimeError(f"TOPP-RA found no parametrisation of the {name}")
        traj = inst.compute_trajectory(0.0, 0.0)
        duration = float(traj.duration)
        extra = {"path": name, "length_mm": path.L, "gridpoints": TOPP_GRID, "duration_s": duration}
        if name == "line":
            extra["closed_form_s"] = line_min_time(path)
        summary.append(extra)
        note = f"T={duration:.6f} s" + (f", closed form {extra['closed_form_s']:.6f} s" if name == "line" else "")
        timed(f"topp_{name}", "toppra", f"TOPPRA {name} {TOPP_GRID} pts, v+a (params)", f"{name}, Cartesian 3-axis", lambda: solve(), 1, note)
    return summary


def bench_fcl() -> None:
    import fcl

    a = fcl.CollisionObject(fcl.Box(100.0, 100.0, 100.0), fcl.Transform())
    b = fcl.CollisionObject(fcl.Box(50.0, 80.0, 30.0), fcl.Transform(np.array([120.0, 10.0, 0.0])))
    dreq, dres = fcl.DistanceRequest(), fcl.DistanceResult()
    creq, cres = fcl.CollisionRequest(), fcl.CollisionResult()
    timed("collide", "python-fcl", "box-box fcl.distance", "2 fixed boxes, 45 mm apart", lambda: fcl.distance(a, b, dreq, dres), 1)
    timed("collide", "python-fcl", "box-box fcl.collide", "2 fixed boxes, 45 mm apart", lambda: fcl.collide(a, b, creq, cres), 1)


def versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for n in ("roboticstoolbox-python", "pin", "ruckig", "toppra", "python-fcl", "numpy"):
        try:
            out[n] = version(n)
        except PackageNotFoundError:
            out[n] = "absent"
    return out


def table() -> str:
    lines = [
        "| area | tool | operation | inputs | median / call | min / call | calls x repeats | note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        lines.append(
            f"| {r['key']} | {r['tool']} | {r['what']} | {r['inputs']} | {fmt(r['median_s'])} | {fmt(r['min_s'])} | {r['number']} x {r['repeats']} | {r['note']} |"
        )
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-write", action="store_true", help="print only; leave RESULTS.md alone")
    args = ap.parse_args()
    benches = [
        ("roboticstoolbox", bench_puma_kinematics),
        ("pinocchio", bench_dynamics),
        ("ruckig", bench_ruckig),
        ("toppra", bench_toppra),
        ("fcl", bench_fcl),
    ]
    topp = []
    skipped = []
    for name, fn in benches:
        try:
            out = fn()
            if name == "toppra":
                topp = out
        except ImportError as e:
            skipped.append(f"{name}: {e}")
            print(f"  skipped {name}: {e}", file=sys.stderr)
    t = table()
    print()
    print(t)
    now = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = ", load average at start %.1f" % LOAD_AT_START if LOAD_AT_START is not None else ""
    env = f"{platform.python_implementation()} {platform.python_version()}, {cpu}, {os.cpu_count()} cores{load}"
    vers = ", ".join(f"{k} {v}" for k, v in versions().items())
    if not args.no_write:
        md = [
            "# Peer timings",
            "",
            f"Measured {now} with `benches/peers/.venv/bin/python benches/peers/timings.py` "
            "(or `bash benches/peers/run.sh`).",
            "",
            f"Machine: {env}. Versions: {vers}.",
            "",
            f"Method: `timeit.Timer.autorange` picks the calls per repeat (>= 0.2 s, whole cycles over the inputs), "
            f"{REPEATS} repeats; per-call median and minimum of the repeats. Each call takes the next input row.",
            "Single-threaded Python calls into each tool's compiled core; the Python call overhead "
            "(~0.1-1 µs) is included; a Rust caller does not pay it.",
            "",
            t,
            "",
        ]
        if topp:
            md += ["TOPP-RA paths (x,y,z in mm, |v_i| <= 250 mm/s, |a_i| <= 1000 mm/s^2, rest to rest, "
                   f"{TOPP_GRID} gridpoints, ParametrizeConstAccel):", ""]
            for s in topp:
                extra = f", closed-form trapezoid {s['closed_form_s']:.6f} s" if "closed_form_s" in s else ""
                md.append(f"- {s['path']}: length {s['length_mm']:.3f} mm, duration {s['duration_s']:.6f} s{extra}")
            md += [f"- line {TOPP_LINE[0]} -> {TOPP_LINE[1]} mm; circle centre {TOPP_CIRCLE[0]} mm, radius {TOPP_CIRCLE[1]} mm, in z = const, from angle 0 counter-clockwise", ""]
        if skipped:
            md += ["Skipped: " + "; ".join(skipped), ""]
        (HERE / "RESULTS.md").write_text("\n".join(md), encoding="utf-8")
        (HERE / "results.json").write_text(json.dumps({"date": now, "env": env, "versions": versions(), "results": results, "toppra": topp}, indent=1) + "\n")
        print(f"\nwrote {(HERE / 'RESULTS.md').relative_to(REPO)} and results.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
