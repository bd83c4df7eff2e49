"""Studies: many variants of one scene (interface.md, "Additions", Studies).

    radsim study STUDY.json [--out DIR] [--scheduler ADDRESS] [--workers N]
    python3 -m radsim study STUDY.json ...              # the same
    radsim.study.run("study.json", out="study-out")     # from Python

A study file::

    { "scene": "office/scene.json",
      "variants": [ { "name": "base" },
                    { "name": "light-walls", "set": { "materials.wall.reflectance": 0.8 } },
                    { "name": "dim", "set": { "luminaires.L1.dimming": 0.5 } } ] }

Each variant is the scene with its ``set`` applied (a dotted path into the
scene's JSON: dict keys, and list items by their ``name`` or index),
solved and written to ``DIR/<variant>/`` as `radsim solve` writes; the
results gather into ``DIR/study.csv`` (``variant,status,set,Eavg,Emin,U0,
time_s,message``: one row per variant and sensor set, `set` the sensor set's
name, or one row with `set` empty for a variant without sensors or one that
failed) and ``DIR/study.parquet`` where
pandas has a Parquet engine. Variants run on a local process pool (``--workers``,
default: one per core), or on a Dask distributed cluster (``--scheduler
tcp://host:8786``; a lost worker's variants run again elsewhere). A failing
variant costs only itself: its row says ``failed`` with the message. A re-run
skips the variants whose outputs are there and were made of the same scene
and settings (``DIR/<variant>/variant.json``).

Exit status: 0 every variant solved; 1 some failed (see the table); 2 the
study file or the command line is wrong.
"""

import argparse
import concurrent.futures
import copy
import csv
import hashlib
import json
import multiprocessing
import os
import re
import sys
import time

from . import InputError, LimitError, Scene

COLUMNS = ["variant", "status", "set", "Eavg", "Emin", "U0", "time_s", "message"]


def _fail(where, what):
    raise InputError(f"{where}: {what}")


def read_study(path):
    """The study file, checked: (scene path, [variants]) with each variant a
    dict of name and set. Raises InputError naming the file and place."""
    try:
        with open(path, "rb") as f:
            text = f.read()
    except OSError as e:
        _fail(path, f"cannot open the study file ({e.strerror})")
    try:
        doc = json.loads(text)
    except ValueError as e:
        _fail(path, f"not JSON ({e})")
    if not isinstance(doc, dict):
        _fail(path, "a study is a JSON object with \"scene\" and \"variants\"")
    unknown = set(doc) - {"scene", "variants", "comment", "description"}
    if unknown:
        _fail(path, f"unknown key \"{sorted(unknown)[0]}\" (scene, variants)")
    if not isinstance(doc.get("scene"), str) or not doc["scene"]:
        _fail(path, "scene: the scene file, a path relative to the study file")
    variants = doc.get("variants")
    if not isinstance(variants, list) or not variants:
        _fail(path, "variants: a list of at least one {\"name\": ..., \"set\": {...}}")
    seen = set()
    out = []
    for i, v in enumerate(variants):
        where = f"{path}: variants[{i}]"
        if not isinstance(v, dict):
            _fail(where, "a variant is an object {\"name\": ..., \"set\": {...}}")
        extra = set(v) - {"name", "set", "comment"}
        if extra:
            _fail(where, f"unknown key \"{sorted(extra)[0]}\" (name, set)")
        name = v.get("name")
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}", name):
            _fail(where + ".name", "a name of letters, digits, '.', '_' and '-' (it names a "
                  "directory), starting with a letter or digit")
        if name in seen:
            _fail(where + ".name", f"'{name}' is the name of an earlier variant")
        seen.add(name)
        sets = v.get("set", {})
        if not isinstance(sets, dict):
            _fail(where + ".set", "an object of \"dotted.path\": value")
        out.append({"name": name, "set": sets})
    scene = doc["scene"]
    if not os.path.isabs(scene):
        scene = os.path.join(os.path.dirname(os.path.abspath(path)), scene)
    return scene, out


def apply_set(doc, sets, where):
    """Sets each dotted path of `sets` in the scene document `doc` (in place).
    A path's parts are dict keys, or for a list an item's "name" or index;
    the last part may be new. Raises InputError naming the path."""
    for path, value in sets.items():
        parts = path.split(".")
        node = doc
        for k, part in enumerate(parts):
            last = k == len(parts) - 1
            here = ".".join(parts[:k + 1])
            if isinstance(node, dict):
                if last:
                    node[part] = copy.deepcopy(value)
                elif part in node:
                    node = node[part]
                else:
                    _fail(f"{where}: set \"{path}\"", f"the scene has no {here}")
            elif isinstance(node, list):
                item = next((x for x in node if isinstance(x, dict) and x.get("name") == part),
                            None)
                if item is None and re.fullmatch(r"\d+", part) and int(part) < len(node):
                    item = int(part)
                if item is None:
                    _fail(f"{where}: set \"{path}\"", f"the scene has no {here} (no item of "
                          "that name, nor an index)")
                if last:
                    idx = item if isinstance(item, int) else node.index(item)
                    node[idx] = copy.deepcopy(value)
                else:
                    node = node[item] if isinstance(item, int) else item
            else:
                _fail(f"{where}: set \"{path}\"", f"{'.'.join(parts[:k])} is a value, not an "
                      "object or a list")
    return doc


def _fingerprint(scene_path, scene_text, variant):
    """What a variant's outputs were made of: the scene file, the files it
    names (OBJ meshes, photometric files) and the variant's settings."""
    h = hashlib.sha256()
    h.update(scene_text)
    h.update(json.dumps(variant, sort_keys=True).encode())
    try:
        doc = json.loads(scene_text)
        base = os.path.dirname(scene_path)
        named = [s.get("obj") for s in doc.get("surfaces", []) if isinstance(s, dict)]
        named += [l.get("file") for l in doc.get("luminaires", []) if isinstance(l, dict)]
        for rel in named:
            if isinstance(rel, str):
                with open(os.path.join(base, rel), "rb") as f:
                    h.update(hashlib.sha256(f.read()).digest())
    except (ValueError, OSError, AttributeError):
        pass  # the solve will say what is wrong
    return h.hexdigest()[:16]


def _done(out_dir, fingerprint):
    try:
        with open(os.path.join(out_dir, "variant.json")) as f:
            mark = json.load(f)
        return mark.get("fingerprint") == fingerprint and \
            os.path.exists(os.path.join(out_dir, "report.json"))
    except (OSError, ValueError):
        return False


def _rows(name, report, status="ok", message=""):
    """study.csv's rows of one variant: one per sensor set (`set` its name),
    or one with `set` empty."""
    t = report.get("timings_s", {}).get("total", "") if report else ""
    sensors = report.get("sensors", []) if report else []
    if not sensors:
        return [[name, status, "", "", "", "", t, message]]
    return [[name, status, s["name"], s.get("lux_avg", ""), s.get("lux_min", ""),
             s.get("uniformity_U0", ""), t, message] for s in sensors]


def run_variant(scene_path, variant, out_dir, threads=None, skip_done=True):
    """Solves one variant into out_dir; returns its rows of study.csv. Never
    raises for the variant's own errors: a failed variant is rows with
    status "failed" and the message."""
    name, sets = variant["name"], variant["set"]
    t0 = time.perf_counter()
    try:
        with open(scene_path, "rb") as f:
            text = f.read()
        fp = _fingerprint(scene_path, text, variant)
        if skip_done and _done(out_dir, fp):
            with open(os.path.join(out_dir, "report.json")) as f:
                return _rows(name, json.load(f), message="finished by an earlier run")
        scene = Scene.load(scene_path)
        apply_set(scene.doc, sets, f"variant '{name}'")
        sol = scene.solve(threads=threads)
        sol.write(out_dir)
        with open(os.path.join(out_dir, "variant.json.tmp"), "w") as f:
            json.dump({"variant": variant, "scene": scene_path, "fingerprint": fp}, f, indent=1)
        os.replace(os.path.join(out_dir, "variant.json.tmp"),
                   os.path.join(out_dir, "variant.json"))
        return _rows(name, sol.report)
    except (InputError, LimitError, OSError, KeyError, ValueError, RuntimeError) as e:
        rows = _rows(name, None, status="failed", message=str(e).splitlines()[0] if
                     str(e) else type(e).__name__)
        rows[0][6] = round(time.perf_counter() - t0, 3)
        return rows


def _task(args):
    return run_variant(*args)


def run(study, out=None, scheduler=None, workers=None, log=sys.stderr):
    """Runs a study file; returns the rows written to OUT/study.csv."""
    scene_path, variants = read_study(os.fspath(study))
    if out is None:
        out = os.path.join("radsim-out", os.path.splitext(os.path.basename(study))[0])
    os.makedirs(out, exist_ok=True)
    cores = os.cpu_count() or 1
    n = workers or (None if scheduler else cores)
    # Threads per solve: the cores shared among the local workers.
    threads = max(1, cores // n) if n else None
    jobs = [(scene_path, v, os.path.join(out, v["name"]), threads) for v in variants]
    results = {}
    if scheduler:
        from distributed import Client
        with Client(scheduler, timeout="30s") as client:
            futures = client.map(_task, jobs, key=[f"radsim-{v['name']}-{time.time_ns()}"
                                                  for v in variants], pure=False, retries=2)
            for v, f in zip(variants, futures):
                results[v["name"]] = f.result()
                if log:
                    print(f"radsim study: {v['name']}: {results[v['name']][0][1]}", file=log)
    elif n == 1:
        for job in jobs:
            results[job[1]["name"]] = _task(job)
    else:
        # Spawned, not forked: a fork of a process with TBB's threads may hang.
        ctx = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
            futs = {pool.submit(_task, job): job[1]["name"] for job in jobs}
            for f in concurrent.futures.as_completed(futs):
                name = futs[f]
                try:
                    results[name] = f.result()
                except concurrent.futures.process.BrokenProcessPool as e:
                    results[name] = _rows(name, None, "failed",
                                          f"its worker process died ({e})")
                if log:
                    print(f"radsim study: {name}: {results[name][0][1]}", file=log)
    rows = [r for v in variants for r in results[v["name"]]]
    tmp = os.path.join(out, "study.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        w.writerows(rows)
    os.replace(tmp, os.path.join(out, "study.csv"))
    try:
        import pandas
        pandas.read_csv(os.path.join(out, "study.csv")).to_parquet(
            os.path.join(out, "study.parquet"))
    except Exception:  # no pandas or no Parquet engine: the CSV alone
        pass
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(prog="radsim study",
                                description="solve the variants of a study file")
    p.add_argument("study")
    p.add_argument("--out", help="output directory (default ./radsim-out/<study name>)")
    p.add_argument("--scheduler", help="a Dask distributed scheduler's address (tcp://host:8786)")
    p.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return 2 if e.code else 0
    if a.workers is not None and not 1 <= a.workers <= 1024:
        print("radsim: study: --workers must be in [1, 1024]", file=sys.stderr)
        return 2
    try:
        rows = run(a.study, a.out, a.scheduler, a.workers)
    except InputError as e:
        print(f"radsim: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"radsim: study: {e}", file=sys.stderr)
        return 1
    failed = sorted({r[0] for r in rows if r[1] != "ok"})
    out = a.out or os.path.join("radsim-out", os.path.splitext(os.path.basename(a.study))[0])
    print(f"radsim study: {len({r[0] for r in rows})} variants, {len(failed)} failed; "
          f"{os.path.join(out, 'study.csv')}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
