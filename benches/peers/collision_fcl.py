#!/usr/bin/env python3
"""python-fcl (FCL 0.7) beside LM's collision world (issue #18).

Writes runtime/tests/data/collision_fcl.json: the distance between pairs of
the models' meshes (the default cell's finger, cube, pallet and table, in mm)
at poses TRSF(x, y, z, psi, theta, phi) (ZYX, as lm's `math::trsf`), as FCL
measures it on the triangle meshes (BVH of OBB-RSS). The meshes are convex,
so these are also the distances between their hulls, which LM checks;
runtime/tests/collision.rs compares LM's distances with these. It also
times FCL's distance query per pair, for BENCHMARKS.md.

Not run in CI. Setup: `pip install python-fcl numpy`; run from the repo
root: `python3 benches/peers/collision_fcl.py`.
"""
import json
import math
import os
import time

import fcl
import numpy as np

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def load_obj(path):
    vs, fs = [], []
    with open(os.path.join(ROOT, path)) as f:
        for line in f:
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                vs.append([float(x) for x in p[1:4]])
            elif p[0] == "f":
                fs.append([int(x.split("/")[0]) - 1 for x in p[1:4]])
    return np.array(vs), np.array(fs)


def trsf(x, y, z, psi, theta, phi):
    def rz(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    def ry(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def rx(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    return fcl.Transform(rz(psi) @ ry(theta) @ rx(phi), np.array([x, y, z]))


def bvh(path):
    v, f = load_obj(path)
    m = fcl.BVHModel()
    m.beginModel(len(v), len(f))
    m.addSubModel(v, f)
    m.endModel()
    return m


CASES = [
    ("models/gripper/finger.obj", [0, 0, 0, 0, 0, 0], "models/objects/cube.obj", [60, 5, -10, 0.3, 0, 0]),
    ("models/gripper/finger.obj", [0, 0, 100, 0, 1.2, 0.4], "models/objects/cube.obj", [10, 20, 0, 0, 0, 0]),
    ("models/objects/cube.obj", [0, 0, 0, 0.7, 0.2, 0.1], "models/objects/pallet.obj", [150, -120, 45, -0.4, 0, 0.3]),
    ("models/gripper/finger.obj", [300, 0, 80, 0, 3.0, 0], "models/objects/table.obj", [600, 0, 0, 0, 0, 0]),
    ("models/objects/pallet.obj", [700, -250, 200, 1.0, 0.5, 0.2], "models/objects/table.obj", [600, 0, 0, 0, 0, 0]),
    ("models/gripper/finger.obj", [0, 0, 0, 0, 0, 0], "models/gripper/finger.obj", [45, 7, 3, 2.0, 0.1, -0.3]),
]


def main():
    out = []
    req = fcl.DistanceRequest(enable_nearest_points=False)
    for a, pa, b, pb in CASES:
        oa = fcl.CollisionObject(bvh(a), trsf(*pa))
        ob = fcl.CollisionObject(bvh(b), trsf(*pb))
        res = fcl.DistanceResult()
        d = fcl.distance(oa, ob, req, res)
        n = 2000
        t0 = time.perf_counter()
        for _ in range(n):
            fcl.distance(oa, ob, req, fcl.DistanceResult())
        us = (time.perf_counter() - t0) / n * 1e6
        out.append({"a": a, "pose_a": pa, "b": b, "pose_b": pb, "distance_mm": d, "fcl_us": us})
        print(f"{os.path.basename(a)} – {os.path.basename(b)}: {d:.6f} mm, {us:.2f} µs per query")
    path = os.path.join(ROOT, "runtime", "tests", "data", "collision_fcl.json")
    with open(path, "w") as f:
        json.dump({"generator": "benches/peers/collision_fcl.py", "fcl": "python-fcl 0.7.0.11", "cases": out}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
