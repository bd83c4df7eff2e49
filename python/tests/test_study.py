"""Studies (python/radsim/study.py): a local pool, a Dask cluster that loses
a worker mid-study, re-runs that skip finished variants, failing variants."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

import radsim

DATA = os.environ.get("RADSIM_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "data"))
RADSIM = os.path.join(os.path.dirname(radsim.__file__), "..", "..", "cli", "radsim")
OFFICE = os.path.abspath(os.path.join(DATA, "office", "scene.json"))


def write_study(path, variants):
    path.write_text(json.dumps({"scene": OFFICE, "variants": variants}))
    return path


def table(out):
    with open(out / "study.csv", newline="") as f:
        return list(csv.DictReader(f))


def solved(sets):
    """A variant solved directly, as the study should have solved it."""
    scene = radsim.Scene.load(OFFICE)
    radsim.study.apply_set(scene.doc, sets, "test")
    return {s["name"]: s for s in scene.solve().report["sensors"]}


def test_a_local_study_solves_each_variant_skips_finished_ones_and_isolates_failures(tmp_path):
    variants = [{"name": "base"},
                {"name": "light-walls", "set": {"materials.wall.reflectance": 0.8}},
                {"name": "dim", "set": {"materials.luminaire.emission": {"flux": 12.5}}},
                {"name": "too-bright", "set": {"materials.wall.reflectance": 1.5}},
                {"name": "no-such", "set": {"materials.glass.reflectance": 0.1}}]
    study = write_study(tmp_path / "study.json", variants)
    out = tmp_path / "out"
    run = subprocess.run([RADSIM, "study", str(study), "--out", str(out), "--workers", "2"],
                         capture_output=True, text=True)
    assert run.returncode == 1, run.stderr  # two variants failed
    assert "5 variants, 2 failed" in run.stdout
    rows = table(out)
    assert list(rows[0]) == radsim.study.COLUMNS
    by = {}
    for r in rows:
        by.setdefault(r["variant"], []).append(r)
    assert [r["variant"] for r in rows] == ["base"] * 2 + ["light-walls"] * 2 + ["dim"] * 2 + \
        ["too-bright", "no-such"]
    for name, sets in [("base", {}), ("light-walls", {"materials.wall.reflectance": 0.8}),
                       ("dim", {"materials.luminaire.emission": {"flux": 12.5}})]:
        want = solved(sets)
        assert [r["set"] for r in by[name]] == list(want)
        for r in by[name]:
            assert r["status"] == "ok"
            s = want[r["set"]]
            assert float(r["Eavg"]) == pytest.approx(s["lux_avg"], rel=1e-12)
            assert float(r["Emin"]) == pytest.approx(s["lux_min"], rel=1e-12)
            assert float(r["U0"]) == pytest.approx(s["uniformity_U0"], rel=1e-12)
        assert (out / name / "sensors.csv").exists() and (out / name / "variant.json").exists()
    assert float(by["light-walls"][0]["Eavg"]) > float(by["base"][0]["Eavg"])
    assert by["too-bright"][0]["status"] == "failed"
    assert "materials.wall.reflectance: 1.5 is not below 1" in by["too-bright"][0]["message"]
    assert by["no-such"][0]["status"] == "failed"
    assert "the scene has no materials.glass" in by["no-such"][0]["message"]
    assert not (out / "too-bright" / "report.json").exists()

    # Again: the finished variants are skipped (their rows as before), the failed ones run again.
    again = subprocess.run([RADSIM, "study", str(study), "--out", str(out), "--workers", "1"],
                           capture_output=True, text=True)
    assert again.returncode == 1
    rows2 = table(out)
    for r, r2 in zip(rows, rows2):
        assert (r2["variant"], r2["Eavg"], r2["Emin"], r2["U0"]) == \
            (r["variant"], r["Eavg"], r["Emin"], r["U0"])
        if r["status"] == "ok":
            assert r2["message"] == "finished by an earlier run"
    # A changed variant is solved again.
    variants[1]["set"]["materials.wall.reflectance"] = 0.7
    write_study(study, variants)
    radsim.study.run(study, out, workers=1, log=None)
    lw = [r for r in table(out) if r["variant"] == "light-walls"]
    assert lw[0]["message"] == ""
    assert float(lw[0]["Eavg"]) < float(by["light-walls"][0]["Eavg"])


@pytest.mark.parametrize("text, message", [
    ("{", "not JSON"),
    ('{"scene": "x.json"}', "variants: a list"),
    ('{"scene": "x.json", "variants": [{"name": "a/b"}]}', "variants[0].name"),
    ('{"scene": "x.json", "variants": [{"name": "a"}, {"name": "a"}]}', "earlier variant"),
    ('{"scene": "x.json", "variants": [{"name": "a", "sett": {}}]}', 'unknown key "sett"'),
])
def test_a_bad_study_file_is_exit_2_with_one_line(tmp_path, text, message):
    study = tmp_path / "bad.json"
    study.write_text(text)
    run = subprocess.run([RADSIM, "study", str(study), "--out", str(tmp_path / "o")],
                         capture_output=True, text=True)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and message in run.stderr and str(study) in run.stderr


def test_a_dask_study_finishes_and_loses_nothing_when_a_worker_dies(tmp_path):
    distributed = pytest.importorskip("distributed")
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(radsim.__file__)))
    sched_file = tmp_path / "scheduler.json"
    procs = []

    def start(cmd):
        p = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
        procs.append(p)
        return p

    try:
        start(["dask-scheduler", "--port", "0", "--no-dashboard",
               "--scheduler-file", str(sched_file)])
        address = None
        for _ in range(600):  # the scheduler writes its file once it listens
            try:
                address = json.loads(sched_file.read_text())["address"]
                break
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        assert address, "the scheduler did not start"
        workers = [start(["dask-worker", "--no-nanny", "--nthreads", "1", "--no-dashboard",
                          "--scheduler-file", str(sched_file)]) for _ in range(2)]
        with distributed.Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
        variants = [{"name": f"wall-{r}", "set": {"materials.wall.reflectance": r}}
                    for r in (0.3, 0.4, 0.5, 0.6, 0.7, 0.8)]
        study = write_study(tmp_path / "study.json", variants)
        out = tmp_path / "out"
        run = subprocess.Popen([RADSIM, "study", str(study), "--out", str(out), "--scheduler",
                                address], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        # Mid-study: once the first variant is written, one worker dies outright.
        deadline = time.time() + 300
        while not any((out / v["name"] / "variant.json").exists() for v in variants):
            assert run.poll() is None and time.time() < deadline
            time.sleep(0.05)
        os.killpg(workers[0].pid, signal.SIGKILL)
        workers[0].wait()  # reaped: a zombie's pid would still look alive to the staging clean-up
        finished = sum((out / v["name"] / "variant.json").exists() for v in variants)
        assert finished < len(variants)  # the kill came mid-study
        stdout, stderr = run.communicate(timeout=600)
        assert run.returncode == 0, stderr
        rows = table(out)
        assert all(r["status"] == "ok" for r in rows), (rows, stderr)
        assert sorted({r["variant"] for r in rows}) == sorted(v["name"] for v in variants)
        eavg = [float(next(r for r in rows if r["variant"] == v["name"])["Eavg"])
                for v in variants]
        assert eavg == sorted(eavg), eavg  # lighter walls, more light
        for v in variants:
            assert (out / v["name"] / "report.json").exists()
            left = os.listdir(out / v["name"])
            assert not any(n.startswith(".radsim-staging") for n in left), (v["name"], left, stderr)
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait()
