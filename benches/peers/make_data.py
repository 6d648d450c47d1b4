#!/usr/bin/env python3
"""Writes the reference data files that the Rust tests compare against (runtime/tests/data/).

Every value comes from an established peer tool (Robotics Toolbox for Python, Ruckig,
Pinocchio), never from this project's own code. Run inside benches/peers/.venv
(see setup.sh). Each file is seeded, so re-running gives identical files.

Besides writing, the script checks each peer against an independent computation
(hand-written DH product, closed-form 1-axis time-optimal move, pinocchio vs toolbox)
and exits non-zero if a check fails: reference data nobody cross-checked is not kept.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import warnings
from pathlib import Path

import numpy as np

warnings.filterwarnings("ignore")  # the toolbox warns about deprecated helpers on import

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # topp_paths.py
REPO = HERE.parent.parent
DATA = REPO / "runtime" / "tests" / "data"

# Seeds: one per file, so that adding rows to one file does not change another.
SEED_FK = 560
SEED_RUCKIG = 1984
SEED_RNEA = 6560
SEED_ARMS = 5

# Joint limits the brief asks for [deg]; asserted equal to the toolbox's own qlim.
PUMA_LIMITS_DEG = [(-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266)]

# Ruckig runs with jerk = +inf, its exact second-order (acceleration-limited) mode.
# RUCKIG_JERK_CHECK is the "very large jerk" variant it is compared against.
RUCKIG_JERK = math.inf
RUCKIG_JERK_CHECK = 1e9

fails: list[str] = []


def check(ok: bool, what: str) -> None:
    if not ok:
        fails.append(what)
        print(f"CHECK FAILED: {what}", file=sys.stderr)


def g17(x: float) -> str:
    """17 significant digits: enough to round-trip any f64 exactly."""
    v = float(x)
    if v == 0.0:
        v = 0.0  # no "-0"
    return f"{v:.17g}"


def write_csv(path: Path, header: list[str], rows: list[list]) -> None:
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(c if isinstance(c, str) else g17(c) for c in r) + "\n")
    print(f"wrote {path.relative_to(REPO)} ({len(rows)} rows)")


# --------------------------------------------------------------------------------------
# Puma 560 (toolbox DH model)
# --------------------------------------------------------------------------------------


def puma():
    import roboticstoolbox as rtb

    return rtb.models.DH.Puma560()


def dh_standard(d, a, alpha, theta):
    """Standard DH link transform Rz(theta) Tz(d) Tx(a) Rx(alpha), independent of the toolbox."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def puma_qlim_checked(p) -> np.ndarray:
    qlim = np.asarray(p.qlim)  # shape (2, 6)
    want = np.radians(np.array(PUMA_LIMITS_DEG, dtype=float)).T
    check(np.allclose(qlim, want, atol=1e-6), f"toolbox Puma560 qlim {np.degrees(qlim)} != brief")
    return want


def make_puma_fk() -> None:
    p = puma()
    check(np.allclose(p.base.A, np.eye(4)) and np.allclose(p.tool.A, np.eye(4)), "Puma560 base/tool not identity")
    check(all(link.offset == 0 for link in p.links), "Puma560 has non-zero joint offsets")
    check(not p.mdh, "Puma560 is not standard DH")
    lo, hi = puma_qlim_checked(p)
    rng = np.random.default_rng(SEED_FK)
    header = ["q1", "q2", "q3", "q4", "q5", "q6", "x", "y", "z"] + [f"r{i}{j}" for i in range(3) for j in range(3)]
    rows = []
    worst = 0.0
    for _ in range(50):
        q = rng.uniform(lo, hi)
        T = p.fkine(q).A
        # independent product of the same DH table
        M = np.eye(4)
        for link, qi in zip(p.links, q):
            M = M @ dh_standard(link.d, link.a, link.alpha, qi + link.offset)
        worst = max(worst, float(np.abs(M - T).max()))
        rows.append(list(q) + list(T[:3, 3] * 1000.0) + list(T[:3, :3].reshape(-1)))
    check(worst < 1e-12, f"Puma560 fkine differs from hand DH product by {worst}")
    print(f"  puma560 fkine vs hand-written DH product: max |diff| = {worst:.2e} (m / unitless)")
    write_csv(DATA / "puma560_fk.csv", header, rows)


# --------------------------------------------------------------------------------------
# Ruckig: time-optimal moves with unlimited jerk and non-zero boundary velocities
# --------------------------------------------------------------------------------------


def min_time_1axis(p0, v0, p1, v1, vmax, amax) -> float:
    """Closed-form minimum time of a double integrator |v|<=vmax, |a|<=amax, a(0), a(T) free.

    The optimum is bang(-bang) with an optional cruise at +-vmax: first accelerate with
    sign s to a peak velocity vp, then with -s to v1. Both signs are tried; the feasible
    one with the shorter time wins. Written independently of Ruckig to check it.
    """
    d = p1 - p0
    best = math.inf
    for s in (1.0, -1.0):
        # in the frame where the first phase accelerates positively
        dd, a0, a1 = s * d, s * v0, s * v1
        vp2 = amax * dd + 0.5 * (a0 * a0 + a1 * a1)
        if vp2 < 0:
            continue
        vp = math.sqrt(vp2)
        if vp < max(a0, a1) - 1e-12:
            continue
        if vp <= vmax:
            t = (vp - a0) / amax + (vp - a1) / amax
        else:
            dist_ramps = (vmax * vmax - a0 * a0) / (2 * amax) + (vmax * vmax - a1 * a1) / (2 * amax)
            t = (vmax - a0) / amax + (vmax - a1) / amax + (dd - dist_ramps) / vmax
        best = min(best, t)
    return best


def ruckig_solve(p0, v0, p1, v1, vmax, amax, jerk):
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    n = len(p0)
    otg = Ruckig(n)
    inp = InputParameter(n)
    inp.current_position = list(p0)
    inp.current_velocity = list(v0)
    inp.current_acceleration = [0.0] * n
    inp.target_position = list(p1)
    inp.target_velocity = list(v1)
    inp.target_acceleration = [0.0] * n
    inp.max_velocity = list(vmax)
    inp.max_acceleration = list(amax)
    inp.max_jerk = [jerk] * n
    traj = Trajectory(n)
    res = otg.calculate(inp, traj)
    if res not in (Result.Working, Result.Finished):
        raise RuntimeError(f"ruckig failed: {res}")
    return traj


def sampled_motion(traj, n, samples=4001):
    """Positions and velocities at evenly spaced times, shape (samples, n) each.

    Sampled with at_time rather than read from Trajectory.position_extrema, which misses
    the initial braking phase of such moves (known Ruckig issue #215, open in the
    community version): for case 3 it reports a maximum of 1.17 where the axis reaches 2.33.
    """
    ts = np.linspace(0.0, traj.duration, samples)
    ps, vs = np.empty((samples, n)), np.empty((samples, n))
    for k, t in enumerate(ts):
        p, v, _a = traj.at_time(t)
        ps[k], vs[k] = p, v
    return ps, vs


def overshoots(p0, p1, ps_axis) -> bool:
    """True when the axis leaves [min(p0,p1), max(p0,p1)] (braking past, or backing up first)."""
    lo, hi = min(p0, p1), max(p0, p1)
    return bool(ps_axis.min() < lo - 1e-9 or ps_axis.max() > hi + 1e-9)


def ruckig_case_1axis(rng, kind):
    vmax = float(rng.uniform(0.5, 3.0))
    amax = float(rng.uniform(0.5, 10.0))
    p0 = float(rng.uniform(-2, 2))
    if kind == "rest":
        v0 = v1 = 0.0
        p1 = float(rng.uniform(-2, 2))
    elif kind == "v0":
        v0, v1 = float(rng.uniform(-vmax, vmax)), 0.0
        p1 = float(rng.uniform(-2, 2))
    elif kind == "v1":
        v0, v1 = 0.0, float(rng.uniform(-vmax, vmax))
        p1 = float(rng.uniform(-2, 2))
    elif kind == "both":
        v0, v1 = float(rng.uniform(-vmax, vmax)), float(rng.uniform(-vmax, vmax))
        p1 = float(rng.uniform(-2, 2))
    elif kind == "brake":
        # moving fast toward a target closer than the stopping distance: must pass it and return
        v0 = float(rng.uniform(0.6, 1.0)) * vmax * (1 if rng.uniform() < 0.5 else -1)
        stop = v0 * v0 / (2 * amax)
        p1 = p0 + math.copysign(float(rng.uniform(0.1, 0.7)) * stop, v0)
        v1 = 0.0
    elif kind == "backup":
        # target velocity needs more run-up than the distance offers: must back up first
        v1 = float(rng.uniform(0.6, 1.0)) * vmax * (1 if rng.uniform() < 0.5 else -1)
        run = v1 * v1 / (2 * amax)
        p1 = p0 + math.copysign(float(rng.uniform(0.1, 0.7)) * run, v1)
        v0 = 0.0
    elif kind == "reverse":
        # starts moving away from the target
        d = float(rng.uniform(0.3, 2.0)) * (1 if rng.uniform() < 0.5 else -1)
        p1 = p0 + d
        v0 = -math.copysign(float(rng.uniform(0.3, 1.0)) * vmax, d)
        v1 = math.copysign(float(rng.uniform(0.0, 1.0)) * vmax, d)
    elif kind == "cruise":
        # already at the target velocity, target a short way ahead: alone it takes a moment,
        # but it cannot take a little longer (it would have to slow down, stop, go back and
        # speed up again), so it blocks an interval of durations and delays the other axes
        v0 = v1 = float(rng.uniform(0.7, 1.0)) * vmax * (1 if rng.uniform() < 0.5 else -1)
        p1 = p0 + v0 * float(rng.uniform(0.05, 0.2))
    else:
        raise ValueError(kind)
    return [p0], [v0], [p1], [v1], [vmax], [amax]


def max_displacement(T, v0, v1, vmax, amax):
    """Largest p(T)-p(0) of a double integrator from v0 to v1 in time T (vectorised over T):
    +amax up to a peak, optional cruise at vmax, -amax down to v1."""
    vp = 0.5 * (amax * T + v0 + v1)
    ramp = (np.minimum(vp, vmax) ** 2 - v0 * v0) / (2 * amax) + (np.minimum(vp, vmax) ** 2 - v1 * v1) / (2 * amax)
    cruise = np.where(vp > vmax, vmax * (T - (vmax - v0) / amax - (vmax - v1) / amax), 0.0)
    return ramp + cruise


def feasible(T, p0, v0, p1, v1, vmax, amax):
    """Whether one axis can go from (p0,v0) to (p1,v1) in exactly T; the reachable
    displacements in a fixed time form an interval, so two bounds decide it."""
    d = p1 - p0
    ok = T >= abs(v1 - v0) / amax - 1e-12
    return ok & (d <= max_displacement(T, v0, v1, vmax, amax) + 1e-12) & (-d <= max_displacement(T, -v0, -v1, vmax, amax) + 1e-12)


def sync_time(p0, v0, p1, v1, vmax, amax) -> float:
    """Smallest duration every axis can meet exactly, by scanning then bisecting; an
    independent check of Ruckig's time synchronisation (blocked intervals included)."""
    n = len(p0)
    t0 = max(min_time_1axis(p0[i], v0[i], p1[i], v1[i], vmax[i], amax[i]) for i in range(n))

    def all_ok(T):
        T = np.atleast_1d(np.asarray(T, dtype=float))
        ok = np.ones_like(T, dtype=bool)
        for i in range(n):
            ok &= feasible(T, p0[i], v0[i], p1[i], v1[i], vmax[i], amax[i])
        return ok

    if all_ok(t0)[0]:
        return t0
    grid = t0 + np.arange(1, 200001) * 1e-4
    idx = int(np.argmax(all_ok(grid)))
    lo, hi = grid[idx] - 1e-4, grid[idx]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if all_ok(mid)[0]:
            hi = mid
        else:
            lo = mid
    return hi


def make_ruckig() -> None:
    rng = np.random.default_rng(SEED_RUCKIG)
    kinds_1 = ["rest"] * 3 + ["v0"] * 3 + ["v1"] * 3 + ["both"] * 3 + ["brake"] * 3 + ["backup"] * 3 + ["reverse"] * 2
    cases = []
    for k in kinds_1:
        cases.append((k, *ruckig_case_1axis(rng, k)))
    # six-axis: each axis drawn with a kind of its own, so synchronisation mixes profiles
    kinds_6 = (
        [["rest"] * 6] * 3
        + [[str(rng.choice(["v0", "v1", "both"])) for _ in range(6)] for _ in range(9)]
        + [[str(rng.choice(["rest", "both", "brake", "backup", "reverse"])) for _ in range(6)] for _ in range(6)]
        + [["cruise"] + ["rest"] * 5] * 2
    )
    for ks in kinds_6:
        cols = [ruckig_case_1axis(rng, k) for k in ks]
        p0, v0, p1, v1, vmax, amax = ([c[i][0] for c in cols] for i in range(6))
        cases.append(("6:" + "/".join(ks), p0, v0, p1, v1, vmax, amax))

    header = ["case", "dof", "axis", "p0", "v0", "p1", "v1", "vmax", "amax", "duration"]
    rows = []
    worst_closed, worst_jerk, worst_end, worst_sync = 0.0, 0.0, 0.0, 0.0
    summary = []
    for ci, (kind, p0, v0, p1, v1, vmax, amax) in enumerate(cases):
        n = len(p0)
        for i in range(n):
            check(abs(v0[i]) <= vmax[i] and abs(v1[i]) <= vmax[i], f"case {ci}: |v| above vmax")
        traj = ruckig_solve(p0, v0, p1, v1, vmax, amax, RUCKIG_JERK)
        T = traj.duration
        # the same move with a finite, very large jerk converges to the same duration
        Tj = ruckig_solve(p0, v0, p1, v1, vmax, amax, RUCKIG_JERK_CHECK).duration
        worst_jerk = max(worst_jerk, abs(T - Tj))
        # every axis ends exactly on its target state
        pe, ve, _ = traj.at_time(T)
        worst_end = max(worst_end, max(abs(pe[i] - p1[i]) for i in range(n)), max(abs(ve[i] - v1[i]) for i in range(n)))
        # synchronised duration >= each axis' own minimum, and equal for 1 axis
        tmins = [min_time_1axis(p0[i], v0[i], p1[i], v1[i], vmax[i], amax[i]) for i in range(n)]
        check(T >= max(tmins) - 1e-9, f"case {ci}: ruckig {T} shorter than closed-form minimum {max(tmins)}")
        if n == 1:
            worst_closed = max(worst_closed, abs(T - tmins[0]))
        else:
            ts = sync_time(p0, v0, p1, v1, vmax, amax)
            worst_sync = max(worst_sync, abs(T - ts))
        ps, vs = sampled_motion(traj, n)
        ov = [i for i in range(n) if overshoots(p0[i], p1[i], ps[:, i])]
        for i in range(n):
            check(np.abs(vs[:, i]).max() <= vmax[i] * (1 + 1e-12) + 1e-12, f"case {ci} axis {i}: |v| above vmax")
        summary.append((ci, n, kind, T, max(tmins), ov))
        for i in range(n):
            rows.append([str(ci), str(n), str(i), p0[i], v0[i], p1[i], v1[i], vmax[i], amax[i], T])
    check(worst_closed < 1e-9, f"ruckig 1-axis differs from closed form by {worst_closed}")
    check(worst_sync < 1e-9, f"ruckig 6-axis differs from scanned synchronisation time by {worst_sync}")
    print(f"  ruckig 6-axis vs scanned synchronisation time: max |diff| = {worst_sync:.2e} s")
    check(worst_end < 1e-9, f"ruckig end state off by {worst_end}")
    check(worst_jerk < 1e-6, f"ruckig jerk=inf vs jerk=1e9 differ by {worst_jerk}")
    print(f"  ruckig 1-axis vs closed-form minimum time: max |diff| = {worst_closed:.2e} s")
    print(f"  ruckig jerk=inf vs jerk={RUCKIG_JERK_CHECK:g}: max |diff| = {worst_jerk:.2e} s")
    print(f"  ruckig end state vs target: max |diff| = {worst_end:.2e}")
    for ci, n, kind, T, tmin, ov in summary:
        print(f"    case {ci:2d} dof {n} T={T:.6f} s (max axis min {tmin:.6f}) overshoot axes {ov} kind {kind}")
    n_ov = sum(1 for s in summary if s[5])
    check(n_ov >= 6, f"only {n_ov} cases overshoot")
    write_csv(DATA / "ruckig_free_moves.csv", header, rows)


# --------------------------------------------------------------------------------------
# Puma 560 inverse dynamics: pinocchio on the project URDF, toolbox rne on its DH model
# --------------------------------------------------------------------------------------


def rnea_inputs(p):
    lo, hi = puma_qlim_checked(p)
    rng = np.random.default_rng(SEED_RNEA)
    out = []
    for _ in range(30):
        q = rng.uniform(lo, hi)
        qd = rng.uniform(-2.0, 2.0, 6)  # [rad/s]
        qdd = rng.uniform(-5.0, 5.0, 6)  # [rad/s^2]
        out.append((q, qd, qdd))
    return out


RNEA_HEADER = (
    [f"q{i}" for i in range(1, 7)] + [f"qd{i}" for i in range(1, 7)] + [f"qdd{i}" for i in range(1, 7)] + [f"tau{i}" for i in range(1, 7)]
)


def toolbox_rigid_puma():
    """Toolbox Puma560 with motor armature and friction removed: the rigid-body part only,
    which is what a URDF can express and what pinocchio computes."""
    p = puma()
    p = p.nofriction(coulomb=True, viscous=True)
    for link in p.links:
        link.Jm = 0.0
    return p


def make_rne_toolbox() -> list:
    p = toolbox_rigid_puma()
    rows = []
    taus = []
    for q, qd, qdd in rnea_inputs(p):
        tau = np.asarray(p.rne(q, qd, qdd, gravity=[0, 0, -9.81]))
        tau_py = np.asarray(p.rne_python(q, qd, qdd, gravity=[0, 0, -9.81]))
        check(np.allclose(tau, tau_py, atol=1e-9), "toolbox rne C vs python disagree")
        taus.append(tau)
        rows.append(list(q) + list(qd) + list(qdd) + list(tau))
    write_csv(DATA / "puma560_rne_toolbox.csv", RNEA_HEADER, rows)
    return taus


def find_puma_urdf(arg: str | None) -> Path | None:
    cands = [arg] if arg else []
    cands += [str(REPO / "models" / "puma560" / "puma560.urdf"), "/work/wt-robot/models/puma560/puma560.urdf"]
    for c in cands:
        if c and Path(c).is_file():
            return Path(c)
    return None


def make_rnea_pinocchio(urdf: Path, toolbox_taus: list) -> None:
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(urdf))
    check(model.nq == 6 and model.nv == 6, f"{urdf}: expected 6 dof, got nq={model.nq}")
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    data = model.createData()
    p = puma()
    rows = []
    worst = 0.0
    for (q, qd, qdd), tt in zip(rnea_inputs(p), toolbox_taus):
        tau = np.array(pin.rnea(model, data, q, qd, qdd))
        worst = max(worst, float(np.abs(tau - tt).max()))
        rows.append(list(q) + list(qd) + list(qdd) + list(tau))
    print(f"  pinocchio rnea on {urdf} vs toolbox rigid-body rne: max |diff| = {worst:.3e} N.m")
    write_csv(DATA / "puma560_rnea.csv", RNEA_HEADER, rows)


# --------------------------------------------------------------------------------------
# UR5 and Panda from example-robot-data: toolbox ERobot FK, cross-checked with pinocchio
# --------------------------------------------------------------------------------------


def erd_share() -> Path:
    """The package installs its data under site-packages/cmeel.prefix/share/example-robot-data."""
    from importlib.metadata import distribution

    dist = distribution("example-robot-data")
    for f in dist.files or []:
        if str(f).endswith("share/example-robot-data/package.xml"):
            return Path(dist.locate_file(f)).parent
    raise FileNotFoundError("example-robot-data share dir not found")


ARMS = [
    # name, path inside share/example-robot-data, arm joints, end links (first = flange)
    ("ur5", "robots/ur_description/urdf/ur5_robot.urdf", 6, ["tool0", "ee_link"]),
    ("panda", "robots/panda_description/urdf/panda.urdf", 7, ["panda_link8", "panda_hand_tcp"]),
]


def make_arms_fk() -> None:
    import pinocchio as pin
    import xacrodoc.packages as xp
    from roboticstoolbox import Robot
    from roboticstoolbox.models.URDF.URDFRobot import URDF_file

    share = erd_share()
    # the URDFs name their meshes package://example-robot-data/...; the toolbox's xacro pass resolves them
    xp.update_package_cache({"example-robot-data": str(share)})
    out = {
        "generator": "benches/peers/make_data.py",
        "source": "PyPI package example-robot-data, data under site-packages/cmeel.prefix/share/example-robot-data",
        "units": {"q": "rad (prismatic: m)", "position": "mm", "rotation": "row-major 3x3, unitless"},
        "seed": SEED_ARMS,
        "robots": {},
    }
    rng = np.random.default_rng(SEED_ARMS)
    for name, rel, n_arm, ends in ARMS:
        path = share / rel
        raw = path.read_bytes()
        elinks, rname, _ = URDF_file(str(path))
        rob = Robot(elinks, name=rname)
        model = pin.buildModelFromUrdf(str(path))
        data = model.createData()
        check(rob.n == model.nq, f"{name}: toolbox n={rob.n} pinocchio nq={model.nq}")
        # toolbox joint order == pinocchio joint order (both follow the URDF tree depth-first)
        tb_joint_links = sorted((l for l in rob.links if l.isjoint), key=lambda l: l.jindex)
        pin_names = list(model.names)[1:]
        qlim = np.asarray(rob.qlim)
        samples = []
        worst = 0.0
        for _ in range(20):
            q = np.zeros(rob.n)
            q[:n_arm] = rng.uniform(qlim[0, :n_arm], qlim[1, :n_arm])
            pin.framesForwardKinematics(model, data, q)
            poses = {}
            for end in ends:
                T = np.asarray(rob.fkine(q, end=end).A)
                Tp = data.oMf[model.getFrameId(end)].homogeneous
                worst = max(worst, float(np.abs(T - Tp).max()))
                poses[end] = {
                    "position_mm": [float(g17(v)) for v in T[:3, 3] * 1000.0],
                    "rotation": [[float(g17(v)) for v in row] for row in T[:3, :3]],
                }
            samples.append({"q": [float(g17(v)) for v in q], "poses": poses})
        check(worst < 1e-9, f"{name}: toolbox vs pinocchio FK differ by {worst}")
        print(f"  {name}: toolbox ERobot vs pinocchio FK: max |diff| = {worst:.2e}")
        out["robots"][name] = {
            "urdf": f"share/example-robot-data/{rel}",
            "urdf_sha256": hashlib.sha256(raw).hexdigest(),
            "urdf_copy": f"runtime/tests/data/urdf/{path.name}",
            "root_link": rob.links[0].name,
            "end_link": ends[0],
            "other_end_links": ends[1:],
            "joint_names": pin_names,
            "arm_joints": n_arm,
            "toolbox_links_of_joints": [l.name for l in tb_joint_links],
            "note": "joints past arm_joints (Panda fingers) are held at 0" if rob.n > n_arm else "",
            "max_abs_diff_toolbox_vs_pinocchio": worst,
            "samples": samples,
        }
        (DATA / "urdf").mkdir(exist_ok=True)
        (DATA / "urdf" / path.name).write_bytes(raw)
        # panda_description is Apache-2.0, whose copies must carry the licence text
        lic = path.parent.parent / "LICENSE"
        if lic.is_file():
            (DATA / "urdf" / f"LICENSE-{path.parent.parent.name}").write_bytes(lic.read_bytes())
    with open(DATA / "ur5_panda_fk.json", "w", encoding="ascii") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(f"wrote {(DATA / 'ur5_panda_fk.json').relative_to(REPO)}")


# --------------------------------------------------------------------------------------
# TOPP-RA on the two shared Cartesian paths
# --------------------------------------------------------------------------------------


def make_toppra() -> None:
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as con

    from topp_paths import TOPP_AMAX, TOPP_CIRCLE, TOPP_GRID, TOPP_LINE, TOPP_VMAX, line_min_time, paths, phase_plane_time

    ta.setup_logging("WARNING")
    vlim = np.stack([-TOPP_VMAX, TOPP_VMAX], axis=1)
    alim = np.stack([-TOPP_AMAX, TOPP_AMAX], axis=1)
    out = {
        "generator": "benches/peers/make_data.py (toppra, paths from benches/peers/topp_paths.py)",
        "units": {"position": "mm", "s": "mm of arc length", "sd": "mm/s of arc length", "time": "s"},
        "vmax_per_axis": list(TOPP_VMAX),
        "amax_per_axis": list(TOPP_AMAX),
        "boundary": "rest to rest (sd = 0 at both ends)",
        "toppra": {"gridpoints": TOPP_GRID, "parametrizer": "ParametrizeConstAccel", "solver": "seidel (default)",
                   "acceleration_discretization": "interpolation (default)"},
        "paths": {},
    }
    for name, path in paths():
        grid = np.linspace(0.0, path.L, TOPP_GRID)
        inst = algo.TOPPRA(
            [con.JointVelocityConstraint(vlim), con.JointAccelerationConstraint(alim)],
            path,
            gridpoints=grid,
            parametrizer="ParametrizeConstAccel",
        )
        _sdd, sd, _v = inst.compute_parameterization(0.0, 0.0)[:3]
        check(sd is not None, f"toppra found no parametrisation of the {name}")
        T = float(inst.compute_trajectory(0.0, 0.0).duration)
        T_pp = phase_plane_time(path)
        check(abs(T - T_pp) <= 1e-3 * T_pp, f"toppra {name} {T} vs phase-plane {T_pp}")
        print(f"  toppra {name}: T = {T:.6f} s, independent phase-plane sweep (2e5 steps) {T_pp:.6f} s")
        entry = {"length_mm": path.L, "duration_s": T, "phase_plane_duration_s": T_pp}
        if name == "line":
            entry.update({"from_mm": list(TOPP_LINE[0]), "to_mm": list(TOPP_LINE[1]), "closed_form_duration_s": line_min_time(path)})
            check(abs(T - line_min_time(path)) <= 1e-4, f"toppra line {T} vs closed form {line_min_time(path)}")
        else:
            entry.update({"centre_mm": list(TOPP_CIRCLE[0]), "radius_mm": TOPP_CIRCLE[1], "plane": "z = centre z, from angle 0 counter-clockwise"})
        entry["s_mm"] = [float(g17(v)) for v in grid]
        entry["sd_mm_per_s"] = [float(g17(v)) for v in sd]
        out["paths"][name] = entry
    with open(DATA / "toppra_paths.json", "w", encoding="ascii") as f:
        json.dump(out, f)
        f.write("\n")
    print(f"wrote {(DATA / 'toppra_paths.json').relative_to(REPO)}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--puma-urdf", help="Puma 560 URDF for pinocchio (default: models/puma560/puma560.urdf)")
    ap.add_argument("--only", nargs="*", help="subset: fk ruckig rnea arms toppra")
    args = ap.parse_args()
    DATA.mkdir(parents=True, exist_ok=True)
    only = set(args.only or ["fk", "ruckig", "rnea", "arms", "toppra"])
    if "fk" in only:
        make_puma_fk()
    if "ruckig" in only:
        make_ruckig()
    if "rnea" in only:
        taus = make_rne_toolbox()
        urdf = find_puma_urdf(args.puma_urdf or os.environ.get("PUMA_URDF"))
        if urdf is None:
            print("  puma560.urdf not found: puma560_rnea.csv not (re)written", file=sys.stderr)
        else:
            make_rnea_pinocchio(urdf, taus)
    if "arms" in only:
        make_arms_fk()
    if "toppra" in only:
        make_toppra()
    if fails:
        print(f"{len(fails)} check(s) failed", file=sys.stderr)
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
