"""EN EVITANT's planner side by side with OMPL (PyPI `ompl`), BENCHMARKS.md "EN EVITANT".

The scenes are ours (benches/ball_scenes.rs), printed by `plan_cpu --scenes`: a gantry of three
prismatic axes carrying a ball among boxes, so that both sides check a state identically (the ball's
centre at least radius + margin from every box: the exact point-box distance here, parry's
ball-hull distance on our side) and a path's joint-space length is its length in mm on both.
OMPL's edges are checked at 1 mm of travel (`setStateValidityCheckingResolution`), ours
continuously (conservative advancement).

Measured, per scene:
- ours: `plan_cpu SEEDS` (RRT-Connect + shortcuts + fewest via points, one plan per seed):
  median wall and thread-CPU time, median and least path length;
- OMPL RRTConnect: median of SEEDS solves (wall and process CPU time), then the same plus OMPL's
  path simplification (shortcuts, vertex reduction, smoothing) — the counterpart of ours;
- OMPL RRT*: path length after a long budget (`--rrtstar-s`, default 10 s), median of 3 runs.

Writes benches/peers/ompl_results.json and prints a table.
Usage: benches/peers/.venv/bin/python benches/peers/ompl_peer.py [--seeds N] [--rrtstar-s S]
(cargo build --release -p lm-benches --example plan_cpu first).
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from ompl import base as ob, geometric as og, util as ou

ROOT = Path(__file__).resolve().parents[2]
PLAN_CPU = ROOT / "target" / "release" / "examples" / "plan_cpu"
OUT = Path(__file__).resolve().parent / "ompl_results.json"


def point_box(p, lo, hi):
    d2 = 0.0
    for k in range(3):
        v = max(lo[k] - p[k], 0.0, p[k] - hi[k])
        d2 += v * v
    return math.sqrt(d2)


def setup(scene):
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for k in range(3):
        bounds.setLow(k, scene["lo"][k])
        bounds.setHigh(k, scene["hi"][k])
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    clear = scene["radius"] + scene["margin"]
    boxes = scene["boxes"]

    def valid(s):
        p = (s[0], s[1], s[2])
        return all(point_box(p, lo, hi) >= clear for lo, hi in boxes)

    ss.setStateValidityChecker(valid)
    start, goal = space.allocState(), space.allocState()
    for k in range(3):
        start[k] = scene["start"][k]
        goal[k] = scene["goal"][k]
    ss.setStartAndGoalStates(start, goal)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(1.0 / space.getMaximumExtent())
    return ss, si


def rrtconnect(scene, seeds):
    ss, si = setup(scene)
    ss.setPlanner(og.RRTConnect(si))
    wall, cpu, wall_s, cpu_s, raw, simp = [], [], [], [], [], []
    failed = 0
    for _ in range(seeds):
        ss.clear()
        w0, c0 = time.perf_counter(), time.process_time()
        ss.solve(5.0)
        w1, c1 = time.perf_counter(), time.process_time()
        if not ss.haveExactSolutionPath():
            # the budget spent (5 s, as ours): counted in the times
            failed += 1
            wall.append(w1 - w0)
            cpu.append(c1 - c0)
            wall_s.append(w1 - w0)
            cpu_s.append(c1 - c0)
            continue
        raw.append(ss.getSolutionPath().length())
        ss.simplifySolution()
        w2, c2 = time.perf_counter(), time.process_time()
        simp.append(ss.getSolutionPath().length())
        wall.append(w1 - w0)
        cpu.append(c1 - c0)
        wall_s.append(w2 - w0)
        cpu_s.append(c2 - c0)
    med = lambda v: statistics.median(v) if v else None
    return {
        "runs": seeds,
        "failed": failed,
        "solve_wall_median_s": med(wall),
        "solve_cpu_median_s": med(cpu),
        "solve_simplify_wall_median_s": med(wall_s),
        "solve_simplify_cpu_median_s": med(cpu_s),
        "length_raw_median_mm": med(raw),
        "length_simplified_median_mm": med(simp),
    }


def rrtstar(scene, budget, runs=3):
    lengths = []
    for _ in range(runs):
        ss, si = setup(scene)
        obj = ob.PathLengthOptimizationObjective(si)
        # nothing is that short: RRT* uses its whole budget
        obj.setCostThreshold(ob.Cost(0.0))
        ss.setOptimizationObjective(obj)
        ss.setPlanner(og.RRTstar(si))
        ss.solve(budget)
        if not ss.haveExactSolutionPath():
            continue
        lengths.append(ss.getSolutionPath().length())
    return {"rrtstar_budget_s": budget,
            "rrtstar_length_median_mm": statistics.median(lengths) if lengths else None,
            "rrtstar_lengths_mm": lengths}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--rrtstar-s", type=float, default=10.0)
    args = ap.parse_args()
    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    scenes = [json.loads(l) for l in subprocess.run(
        [PLAN_CPU, "--scenes"], check=True, capture_output=True, text=True).stdout.splitlines()]
    ours = {}
    for l in subprocess.run([PLAN_CPU, str(args.seeds)], check=True, capture_output=True,
                            text=True).stdout.splitlines():
        o = json.loads(l)
        ours[o["scene"]] = o
    results = []
    for s in scenes:
        r = {"scene": s["name"], "ours": ours[s["name"]], "ompl_rrtconnect": rrtconnect(s, args.seeds)}
        r["ompl_rrtstar"] = rrtstar(s, args.rrtstar_s)
        results.append(r)
    import ompl
    doc = {
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "command": " ".join(sys.argv),
        "ompl": getattr(ompl, "__version__", "2.0.1"),
        "python": sys.version.split()[0],
        "load_average": os.getloadavg(),
        "results": results,
    }
    OUT.write_text(json.dumps(doc, indent=2) + "\n")
    for r in results:
        print(json.dumps(r))
    sys.stdout.flush()
    # nanobind reports OMPL's bindings' leaks at interpreter exit: not ours
    os._exit(0)


if __name__ == "__main__":
    main()
