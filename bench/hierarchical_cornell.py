#!/usr/bin/env python3
"""Hierarchical against uniform mesh on the Cornell box as a new user writes it
(no max_patch_area, no tolerance): time, leaves, links and the sensors'
difference from the uniform default (docs/performance.md, "Hierarchical mesh").
With REF, the sensors.csv that `radsim bench sensors --scenes cornell-box`
writes (path-traced references per point), both meshes and the scene as
bundled (its tuned max_patch_area) are also compared with the references:
mean, RMS and worst relative error over the points bench sensors judged.

Usage: bench/hierarchical_cornell.py [build/release/cli/radsim] [OUT] [REF]"""
import csv, json, os, statistics, subprocess, sys, time

radsim = sys.argv[1] if len(sys.argv) > 1 else "build/release/cli/radsim"
out = sys.argv[2] if len(sys.argv) > 2 else "/tmp/radsim-hier-bench"
ref = sys.argv[3] if len(sys.argv) > 3 else None
here = os.path.dirname(os.path.abspath(__file__))
src = os.path.join(here, "..", "data", "cornell-box")
os.makedirs(out, exist_ok=True)
scene = json.load(open(os.path.join(src, "scene.json")))
scene["settings"].pop("max_patch_area", None)
scene["settings"].pop("tolerance", None)
for s in scene["surfaces"]:
    if "obj" in s:
        s["obj"] = os.path.join(src, s["obj"])
path = os.path.join(out, "scene.json")
json.dump(scene, open(path, "w"))

def run(mesh, scene_path=path, name=None):
    d = os.path.join(out, name or mesh)
    t = time.time()
    subprocess.run([radsim, "solve", scene_path, "--mesh", mesh, "--out", d, "-q"], check=True)
    lux = [float(r["lux"]) for r in csv.DictReader(open(os.path.join(d, "sensors.csv")))]
    return time.time() - t, lux, json.load(open(os.path.join(d, "report.json")))

tu, lu, ru = run("uniform")
th, lh, rh = run("hierarchical")
e = [(h - u) / u for h, u in zip(lh, lu) if u > 0]
h = rh["hierarchy"]
print(f"uniform      {tu:7.1f} s  {ru['patches']:8d} patches  balance {ru['energy']['balance_rel_error']:.2e}")
print(f"hierarchical {th:7.1f} s  {h['leaves']:8d} leaves  {h['links']} links  "
      f"{h['cluster_links']} cluster links  balance {rh['energy']['balance_rel_error']:.2e}")
print(f"sensors ({len(e)}): hierarchical - uniform mean {100 * statistics.mean(e):+.2f}%, "
      f"worst {100 * max(map(abs, e)):.2f}%; time ratio {th / tu:.1f}")

if ref:
    rows = list(csv.DictReader(open(ref)))
    judged = [i for i, r in enumerate(rows) if r["verdict"] != "dim"]
    truth = [179 * float(r["reference_Y"]) for r in rows]  # lux = 179 lm/W x Y
    tt, lt, rt = run("uniform", os.path.join(src, "scene.json"), "tuned")
    for name, t, lux, n in (("uniform", tu, lu, ru["patches"]), ("as bundled", tt, lt, rt["patches"]),
                            ("hierarchical", th, lh, h["leaves"])):
        err = [(lux[i] - truth[i]) / truth[i] for i in judged]
        print(f"against references ({len(err)} points): {name:12s} {t:6.1f} s {n:8d} patches  "
              f"mean {100 * statistics.mean(err):+.2f}%  rms "
              f"{100 * statistics.mean(e * e for e in err) ** 0.5:.2f}%  worst {100 * max(map(abs, err)):.2f}%")
