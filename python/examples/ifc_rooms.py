#!/usr/bin/env python3
"""An IFC model straight to a lighting study: every IfcSpace gets a point
luminaire under its ceiling and a work-plane grid, and the table says what
each room receives (EN 12464-1's Eavg, Emin, U0).

    PYTHONPATH=build/release/python:.pydeps-ifc python3 python/examples/ifc_rooms.py \
        [MODEL.ifc] [--lumens 1000] [--out DIR]

Default model: the bundled Duplex (data/duplex/Duplex_A_20110907.ifc). Writes
DIR/scene.json (with the luminaires), DIR/rooms.csv and what `radsim solve`
writes, in DIR/solution.
"""
import argparse
import csv
import os
import sys
import time

import radsim
import radsim.ifc

HERE = os.path.dirname(os.path.abspath(__file__))


def light_rooms(scene, lumens):
    """One point luminaire of `lumens` 5 cm under each measured space's ceiling."""
    for space in scene.spaces:
        if space["sensors"] is not None:
            scene.luminaires.append({"name": "L-" + space["sensors"], "point": {"lumens": lumens},
                                     "position": space["luminaire_position"]})


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model", nargs="?",
                   default=os.path.join(HERE, "..", "..", "data", "duplex", "Duplex_A_20110907.ifc"))
    p.add_argument("--lumens", type=float, default=1000.0)
    p.add_argument("--out", default="radsim-out/ifc-rooms")
    a = p.parse_args(argv)
    t0 = time.monotonic()
    scene = radsim.ifc.convert(a.model, a.out)
    t1 = time.monotonic()
    light_rooms(scene, a.lumens)
    with open(os.path.join(a.out, "scene.json"), "w") as f:
        f.write(scene.text())
    sol = scene.solve(seed=1)
    t2 = time.monotonic()
    sol.write(os.path.join(a.out, "solution"))
    by_set = {s["name"]: s for s in sol.report["sensors"]}
    with open(os.path.join(a.out, "rooms.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["space", "long_name", "storey", "floor_m2", "points", "Eavg", "Emin", "U0"])
        for space in scene.spaces:
            s = by_set.get(space["sensors"])
            if s is None:
                continue
            w.writerow([space["name"], space["long_name"], space["storey"],
                        f"{space['floor_area_m2']:.2f}", space["points"], f"{s['lux_avg']:.1f}",
                        f"{s['lux_min']:.1f}", f"{s['uniformity_U0']:.3f}"])
    r = sol.report
    print(f"{a.model}: converted in {t1 - t0:.1f} s, solved in {t2 - t1:.1f} s "
          f"({r['patches']} patches, balance error {r['energy']['balance_rel_error']:.1e}); "
          f"{a.out}/rooms.csv")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
