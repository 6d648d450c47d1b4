#!/usr/bin/env python3
"""Prints our criterion medians next to the peer timings (results.json from timings.py).

Criterion leaves target/criterion/<id...>/new/estimates.json per benchmark; its median
point estimate is in ns. Each criterion id is put in the same area as the peers when its
path names one (fk, ik, rnea/dynamics, otg/ruckig/move, topp, collide/distance); the rest
are listed under "other". Only the standard library: runs with any python3.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent

# area -> words in a criterion id that put it in that area (first match wins)
AREAS = [
    ("ik", ("ik", "inverse")),
    ("fk", ("fk", "forward", "fkine")),
    ("rnea", ("rnea", "rne", "dynamics", "torque")),
    ("otg", ("otg", "ruckig", "move", "jerk", "free")),
    ("topp_line", ("topp_line", "topp/line", "line")),
    ("topp_circle", ("topp_circle", "topp/circle", "circle")),
    ("collide", ("collide", "collision", "distance", "parry")),
]


def fmt(s: float) -> str:
    if s < 1e-3:
        return f"{s * 1e6:.2f} µs"
    if s < 1:
        return f"{s * 1e3:.3f} ms"
    return f"{s:.3f} s"


def area_of(bench_id: str) -> str:
    low = bench_id.lower()
    parts = set(low.replace("-", "_").replace("/", " ").replace("_", " ").split())
    for area, words in AREAS:
        for w in words:
            if ("/" in w or "_" in w) and w in low:
                return area
            if w in parts:
                return area
    return "other"


def criterion_medians(target: Path) -> list[tuple[str, float]]:
    root = target / "criterion"
    out = []
    if not root.is_dir():
        return out
    for est in sorted(root.glob("**/new/estimates.json")):
        bench_id = str(est.parent.parent.relative_to(root))
        if bench_id.startswith("report") or "/report" in bench_id:
            continue
        try:
            med_ns = json.loads(est.read_text())["median"]["point_estimate"]
        except (OSError, KeyError, ValueError):
            continue
        out.append((bench_id, med_ns * 1e-9))
    return out


def main() -> int:
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    ours = criterion_medians(target)
    peers = []
    rj = HERE / "results.json"
    if rj.is_file():
        peers = json.loads(rj.read_text())["results"]
    if not ours:
        print(f"(no criterion results under {target}/criterion: only the peers are listed)")
    rows = []
    for area in [a for a, _ in AREAS] + ["other"]:
        for p in peers:
            if p["key"] == area:
                rows.append((area, f"peer: {p['tool']}", p["what"], p["median_s"]))
        for bid, med in ours:
            if area_of(bid) == area:
                rows.append((area, "ours: criterion", bid, med))
    w = [max(len(r[i]) for r in rows + [("area", "who", "benchmark", 0)]) for i in range(3)]
    print(f"{'area':{w[0]}}  {'who':{w[1]}}  {'benchmark':{w[2]}}  median / call")
    for a, who, what, med in rows:
        print(f"{a:{w[0]}}  {who:{w[1]}}  {what:{w[2]}}  {fmt(med):>12s}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
