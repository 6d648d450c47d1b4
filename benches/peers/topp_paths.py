"""The two TOPP-RA paths shared by timings.py, make_data.py and the Rust TOPP bench, and an
independent phase-plane solver used to check TOPP-RA's durations.

Paths are Cartesian x, y, z [mm] parametrised by arc length s [mm]; the constraints are
per-axis bounds |dq_i/dt| <= TOPP_VMAX_i [mm/s] and |d2q_i/dt2| <= TOPP_AMAX_i [mm/s^2],
rest to rest.
"""

from __future__ import annotations

import math

import numpy as np

TOPP_VMAX = np.array([250.0, 250.0, 250.0])  # [mm/s]
TOPP_AMAX = np.array([1000.0, 1000.0, 1000.0])  # [mm/s^2]
TOPP_LINE = ((400.0, -200.0, 300.0), (400.0, 300.0, 500.0))  # from, to [mm]
TOPP_CIRCLE = ((500.0, 0.0, 400.0), 100.0)  # centre [mm], radius [mm]
TOPP_GRID = 1000


class LinePath:
    """p(s) = a + s*u, s in [0, L] arc length [mm]."""

    dof = 3

    def __init__(self, a, b):
        self.a = np.asarray(a, float)
        d = np.asarray(b, float) - self.a
        self.L = float(np.linalg.norm(d))
        self.u = d / self.L

    def __call__(self, s, order=0):
        s = np.atleast_1d(np.asarray(s, float))
        if order == 0:
            return self.a + s[:, None] * self.u
        if order == 1:
            return np.tile(self.u, (len(s), 1))
        return np.zeros((len(s), 3))

    @property
    def path_interval(self):
        return np.array([0.0, self.L])


class CirclePath:
    """Full circle of radius r [mm] about c in the plane z = c_z, from angle 0
    counter-clockwise, s = arc length [mm]."""

    dof = 3

    def __init__(self, c, r):
        self.c = np.asarray(c, float)
        self.r = float(r)
        self.L = 2 * math.pi * self.r

    def __call__(self, s, order=0):
        s = np.atleast_1d(np.asarray(s, float))
        th = s / self.r
        c, si = np.cos(th), np.sin(th)
        z = np.zeros_like(s)
        if order == 0:
            return np.stack([self.c[0] + self.r * c, self.c[1] + self.r * si, self.c[2] + z], axis=1)
        if order == 1:
            return np.stack([-si, c, z], axis=1)
        return np.stack([-c / self.r, -si / self.r, z], axis=1)

    @property
    def path_interval(self):
        return np.array([0.0, self.L])


def paths():
    return [("line", LinePath(*TOPP_LINE)), ("circle", CirclePath(*TOPP_CIRCLE))]


def line_min_time(path: LinePath) -> float:
    """Rest-to-rest trapezoid along the line; the per-axis bounds cap the path speed/acc."""
    au = np.abs(path.u)
    v = min(TOPP_VMAX[i] / au[i] for i in range(3) if au[i] > 0)
    a = min(TOPP_AMAX[i] / au[i] for i in range(3) if au[i] > 0)
    if v * v / a >= path.L:
        return 2 * math.sqrt(path.L / a)
    return path.L / v + v / a


def phase_plane_time(path, n: int = 200001) -> float:
    """Minimum traversal time by the classic phase-plane sweep on x = sdot^2, written
    independently of TOPP-RA: cap x by the velocity bounds and by the accelerations that
    x alone causes, integrate the largest acceleration forward from rest and the largest
    deceleration backward from rest (explicit Euler on a fine grid), keep the lower curve,
    and integrate dt = ds / sdot."""
    s = np.linspace(0.0, path.L, n)
    ds = s[1] - s[0]
    d1, d2 = path(s, 1), path(s, 2)
    eps = 1e-12
    with np.errstate(divide="ignore"):
        xcap = np.min(np.where(np.abs(d1) > eps, (TOPP_VMAX / np.maximum(np.abs(d1), eps)) ** 2, np.inf), axis=1)
        # with sdd = 0 the path acceleration is d2 * x; it must fit the bounds on its own
        xcap = np.minimum(xcap, np.min(np.where(np.abs(d2) > eps, TOPP_AMAX / np.maximum(np.abs(d2), eps), np.inf), axis=1))

    def u_range(k, x):
        lo, hi = -np.inf, np.inf
        for i in range(3):
            a1, a2 = d1[k, i], d2[k, i]
            if abs(a1) <= eps:
                continue
            b1, b2 = (-TOPP_AMAX[i] - a2 * x) / a1, (TOPP_AMAX[i] - a2 * x) / a1
            lo, hi = max(lo, min(b1, b2)), min(hi, max(b1, b2))
        return lo, hi

    fwd = np.empty(n)
    fwd[0] = 0.0
    for k in range(n - 1):
        fwd[k + 1] = min(xcap[k + 1], max(0.0, fwd[k] + 2 * ds * u_range(k, fwd[k])[1]))
    bwd = np.empty(n)
    bwd[-1] = 0.0
    for k in range(n - 1, 0, -1):
        bwd[k - 1] = min(xcap[k - 1], max(0.0, bwd[k] - 2 * ds * u_range(k, bwd[k])[0]))
    sd = np.sqrt(np.minimum(fwd, bwd))
    return float(np.sum(2 * ds / (sd[1:] + sd[:-1])))
