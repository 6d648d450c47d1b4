"""TOPP-RA's time-optimal durations for the joint paths of LM's slowed lines.

Reads runtime/tests/data/topp_lm_lines_input.json (written by
`LM_TOPP_EXPORT=1 cargo test --release -p lm --test motion3_path_timing --
--test-threads=1`): for each case the joint path q(s) that lm ran along a
straight line (s the distance along the line [mm], q in rad), the joints'
speed and acceleration limits, and the cartesian speed and acceleration.
The path given to TOPP-RA is (q_1 … q_n, s): the joints under their limits
and s under the cartesian ones (on a straight line |v| = ṡ and |a| = |s̈|).
Writes runtime/tests/data/topp_lm_lines.json, which the test reads (CI never
runs Python).
"""

from __future__ import annotations

import json
import pathlib

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "runtime" / "tests" / "data"
GRID = 2000


def duration(case: dict) -> float:
    s = np.asarray(case["s"], float)
    q = np.asarray(case["q"], float)
    keep = np.concatenate(([True], np.diff(s) > 1e-9))
    s, q = s[keep], q[keep]
    # TOPP-RA's solver fails on some of these paths parametrised in mm;
    # on u = s / L in [0, 1] (the same path) it solves them all
    u = s / s[-1]
    way = np.hstack([q, s[:, None]])
    path = ta.SplineInterpolator(u, way, bc_type="natural")
    vmax = np.asarray(case["vmax"] + [case["speed"]], float)
    amax = np.asarray(case["amax"] + [case["acceleration"]], float)
    pc_vel = constraint.JointVelocityConstraint(np.vstack([-vmax, vmax]).T)
    pc_acc = constraint.JointAccelerationConstraint(np.vstack([-amax, amax]).T)
    grid = np.linspace(0.0, 1.0, GRID + 1)
    inst = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
    traj = inst.compute_trajectory(0, 0)
    return float(traj.duration)


def main() -> None:
    cases = json.loads((DATA / "topp_lm_lines_input.json").read_text())["cases"]
    out = {
        "source": "benches/peers/topp_lm_lines.py (toppra, natural cubic spline through lm's samples, ParametrizeConstAccel, %d grid points)" % GRID,
        "cases": {name: {"duration_s": duration(c), "lm_planned_s": c["planned_s"]} for name, c in sorted(cases.items())},
    }
    (DATA / "topp_lm_lines.json").write_text(json.dumps(out, indent=1) + "\n")
    for name, c in out["cases"].items():
        print(f"{name}: TOPP-RA {c['duration_s']:.6f} s, lm {c['lm_planned_s']:.6f} s")


if __name__ == "__main__":
    main()
