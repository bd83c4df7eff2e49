#!/usr/bin/env python3
"""Reuse against fresh solves (issue 19, docs/performance.md "Reuse").

For each scene: a first solve, then on the same radsim.Scene a reflectance
changed, the emitters dimmed and a sensor grid added, each timed against a
fresh solve of the same changed scene (a new radsim.Scene: nothing reused),
with the two answers checked equal byte for byte.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python/bench_reuse.py \
        [--scenes office,fzk-haus] [--out bench-out/reuse.csv]
"""
import argparse
import csv
import os
import sys
import time

import radsim

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def timed(scene, seed):
    t0 = time.perf_counter()
    sol = scene.solve(seed=seed)
    return sol, time.perf_counter() - t0


def changes(scene):
    """(name, edit) pairs: what a designer changes between variants."""
    mats = scene.doc["materials"]
    wall = next((m for m in ("wall", "IfcWallStandardCase") if m in mats), None)
    emitter = next(m for m, v in mats.items() if "emission" in v)

    def reflectance(s):
        s.materials[wall].reflectance = 0.75

    def dim(s):
        e = s.materials[emitter].emission
        key = next(iter(e))
        s.materials[emitter].emission = {key: e[key] * 0.5} if not isinstance(e[key], list) \
            else {key: [v * 0.5 for v in e[key]]}

    def grid(s):
        first = s.doc["sensors"][0]
        g = dict(first.get("grid") or {})
        if not g:
            return
        g["origin"] = [g["origin"][0], g["origin"][1], g["origin"][2] + 0.2]
        s.doc["sensors"].append({"name": "raised", "grid": g})

    return [(f"reflectance of {wall}", reflectance), (f"{emitter} dimmed", dim),
            ("a sensor grid added", grid)]


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--scenes", default="office,fzk-haus")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default="bench-out/reuse.csv")
    a = p.parse_args(argv)
    rows = []
    for name in a.scenes.split(","):
        path = os.path.join(ROOT, "data", name, "scene.json")
        scene = radsim.Scene.load(path)
        sol, t_first = timed(scene, a.seed)
        n = len(sol.patches["area"])
        rows.append((name, n, "first solve", t_first, "", "", ""))
        print(f"{name}: {n} patches, first solve {t_first:.2f} s", flush=True)
        for what, edit in changes(scene):
            edit(scene)
            sol, t_reuse = timed(scene, a.seed)
            fresh, t_fresh = timed(radsim.Scene(scene.doc, scene.path), a.seed)
            same = sol.sensors_csv == fresh.sensors_csv and \
                (sol.patches["radiosity"] == fresh.patches["radiosity"]).all()
            rows.append((name, n, what, t_reuse, t_fresh, "+".join(sol.report["reused"]), same))
            print(f"  {what}: {t_reuse:.2f} s reusing {sol.report['reused']}, fresh "
                  f"{t_fresh:.2f} s ({t_fresh / t_reuse:.1f}x), same answer: {same}", flush=True)
            if not same:
                return 1
    os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
    with open(a.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "patches", "run", "time_s", "fresh_time_s", "reused", "same_answer"])
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
