#!/usr/bin/env python3
"""python-fcl (FCL 0.7) beside LM's collision world (issue #18).

Writes runtime/tests/data/collision_fcl.json: the distance between pairs of
the models' meshes (the default cell's finger, cube, pallet and table, in mm)
at poses TRSF(x, y, z, psi, theta, phi) (ZYX, as lm's `math::trsf`), as FCL
measures it on the triangle meshes (BVH of OBB-RSS). The meshes are convex,
so these are also the distances between their hulls, which LM checks;
runtime/tests/collision.rs compares LM's distances with these. It also
times FCL's distance query per pair, for BENCHMARKS.md.

With `--side-by-side` it runs instead the per-sample check of the
criterion bench benches/benches/collision.rs (arm + gripper vs table and
ten objects) in FCL, on the scene that bench writes (see `side_by_side`).

Not run in CI. Setup: `pip install python-fcl numpy scipy` (or
benches/peers/setup.sh); run from the repo root:
`python3 benches/peers/collision_fcl.py [--side-by-side]`.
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




def side_by_side(scene_path=os.path.join(ROOT, "benches", "peers", "collision_scene.json")):
    """The per-sample check of benches/benches/collision.rs in FCL.

    The scene (every solid's shape and its pose at each of the cycle's 100
    samples: the default cell's PUMA 560, its two fingers, the table, cube,
    pallet and eight more cubes) is written by the criterion bench with
    LM_COLLISION_SCENE=benches/peers/collision_scene.json. Per sample, FCL
    is given the robot's new poses and then (a) collide and distance on each
    of the 49 pairs LM checks (Python calls per pair) and (b) the broad
    phase managers: the robot's solids against the objects, one collide and
    one distance call (self-collision left out). FCL has no joint-swept
    check: this is the check at the samples only, LM's includes the
    between-sample advancement.
    """
    from scipy.spatial import ConvexHull

    with open(scene_path) as f:
        scene = json.load(f)
    fix_y = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=float)  # Rx(-90°): FCL's z to parry's y

    def geometry(shape):
        if "cuboid" in shape:
            return fcl.Box(*[2 * h for h in shape["cuboid"]]), None
        if "cylinder_y" in shape:
            r, h = shape["cylinder_y"]
            return fcl.Cylinder(r, 2 * h), fix_y
        if "ball" in shape:
            return fcl.Sphere(shape["ball"]), None
        if "hull" in shape:
            pts = np.array(shape["hull"])
            hull = ConvexHull(pts)
            faces = []
            for s in hull.simplices:
                faces += [3, int(s[0]), int(s[1]), int(s[2])]
            return fcl.Convex(pts, len(hull.simplices), np.array(faces)), None
        raise ValueError(f"shape {shape}")

    def quat_matrix(w, x, y, z):
        return np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])

    geoms = [geometry(s["shape"]) for s in scene["solids"]]

    def transform(k, pose):
        x, y, z, qw, qx, qy, qz = pose
        r = quat_matrix(qw, qx, qy, qz)
        fix = geoms[k][1]
        return fcl.Transform(r @ fix if fix is not None else r, np.array([x, y, z]))

    samples = scene["samples"]
    objs = [fcl.CollisionObject(g, transform(k, samples[0][k])) for k, (g, _) in enumerate(geoms)]
    robot = [k for k, s in enumerate(scene["solids"]) if s["robot"]]
    pairs = scene["pairs"]
    creq, dreq = fcl.CollisionRequest(), fcl.DistanceRequest()

    def place(i):
        for k in robot:
            objs[k].setTransform(transform(k, samples[i][k]))

    def per_pair(i):
        place(i)
        hit, best = False, math.inf
        for a, b in pairs:
            if fcl.collide(objs[a], objs[b], creq, fcl.CollisionResult()):
                hit = True
            best = min(best, fcl.distance(objs[a], objs[b], dreq, fcl.DistanceResult()))
        return hit, best

    mrobot = fcl.DynamicAABBTreeCollisionManager()
    mrobot.registerObjects([objs[k] for k in robot if scene["solids"][k]["name"] != "puma/base_link"])
    mrobot.setup()
    mworld = fcl.DynamicAABBTreeCollisionManager()
    mworld.registerObjects([objs[k] for k in range(len(objs)) if k not in robot])
    mworld.setup()

    def managed(i):
        place(i)
        mrobot.update()
        cdata = fcl.CollisionData()
        mrobot.collide(mworld, cdata, fcl.defaultCollisionCallback)
        ddata = fcl.DistanceData()
        mrobot.distance(mworld, ddata, fcl.defaultDistanceCallback)
        return cdata.result.is_collision, ddata.result.min_distance

    out = {}
    for name, check in (("fcl_per_pair", per_pair), ("fcl_managers", managed)):
        closest = math.inf
        for i in range(len(samples)):
            hit, d = check(i)
            assert not hit, f"{name}: the bench cycle must not collide (sample {i})"
            closest = min(closest, d)
        rounds = 20
        t0 = time.process_time()
        for _ in range(rounds):
            for i in range(len(samples)):
                check(i)
        us = (time.process_time() - t0) / (rounds * len(samples)) * 1e6
        out[name] = {"us_per_sample_cpu": us, "closest_mm": closest}
        print(f"{name}: {us:.1f} µs CPU per sample, closest approach {closest:.1f} mm")
    return out


if __name__ == "__main__":
    import sys

    if sys.argv[1:] == ["--side-by-side"]:
        side_by_side()
    else:
        main()
