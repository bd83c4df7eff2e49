#!/usr/bin/env python3
"""A building engineer's sweep: wall reflectance against the work plane's
average illuminance and uniformity (EN 12464-1's Eavg and U0 = Emin/Eavg).

    PYTHONPATH=build/release/python python3 python/examples/reflectance_sweep.py \
        [SCENE] [--material wall] [--set workplane] [--out sweep]

Solves SCENE (default: the bundled office) once per reflectance, writes
OUT/sweep.csv and, with matplotlib, OUT/sweep.png.
"""
import argparse
import csv
import os
import sys

import numpy as np

import radsim

HERE = os.path.dirname(os.path.abspath(__file__))


def sweep(scene, material, sensor_set, reflectances, seed=1):
    """(reflectance, Eavg, Emin, U0, seconds) for each reflectance, as report.json
    has them (points inside solids left out)."""
    rows = []
    for rho in reflectances:
        scene.materials[material].reflectance = float(rho)
        sol = scene.solve(seed=seed)
        s = next((s for s in sol.report["sensors"] if s["name"] == sensor_set), None)
        if s is None:
            raise KeyError(f"no sensor set '{sensor_set}'")
        rows.append((float(rho), s["lux_avg"], s["lux_min"], s["uniformity_U0"],
                     sol.report["timings_s"]["total"]))
    return rows


def plot(rows, material, sensor_set, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rho, e_avg, _, u0, _ = (np.array(c) for c in zip(*rows))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(rho, e_avg, "o-", color="tab:blue")
    ax.set_xlabel(f"reflectance of '{material}'")
    ax.set_ylabel(f"Eavg on '{sensor_set}' (lx)", color="tab:blue")
    ax2 = ax.twinx()
    ax2.plot(rho, u0, "s--", color="tab:orange")
    ax2.set_ylabel("U0 = Emin / Eavg", color="tab:orange")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scene", nargs="?",
                   default=os.path.join(HERE, "..", "..", "data", "office", "scene.json"))
    p.add_argument("--material", default="wall")
    p.add_argument("--set", default="workplane", dest="sensor_set")
    p.add_argument("--values", default="0.3,0.4,0.5,0.6,0.7,0.8")
    p.add_argument("--out", default="sweep")
    a = p.parse_args(argv)
    try:
        scene = radsim.Scene.load(a.scene)
        rows = sweep(scene, a.material, a.sensor_set, [float(v) for v in a.values.split(",")])
    except (radsim.InputError, KeyError) as e:
        print(f"reflectance_sweep: {e}", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "sweep.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["reflectance", "Eavg", "Emin", "U0", "time_s"])
        w.writerows(rows)
    try:
        plot(rows, a.material, a.sensor_set, os.path.join(a.out, "sweep.png"))
    except ImportError:
        print("reflectance_sweep: no matplotlib; wrote the table only", file=sys.stderr)
    for r in rows:
        print("reflectance %.2f: Eavg %7.1f lx, Emin %7.1f lx, U0 %.3f (%.1f s)" % r)
    return 0


if __name__ == "__main__":
    sys.exit(main())
