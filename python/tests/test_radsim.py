"""The Python module against exact answers and against the command line.

Run by CTest (python/CMakeLists.txt) with the package built in
build/<preset>/python first on PYTHONPATH.
"""

import csv
import json
import math
import os
import subprocess

import numpy as np
import pytest

import radsim

DATA = os.environ.get("RADSIM_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "data"))
RADSIM = os.path.join(os.path.dirname(radsim.__file__), "..", "..", "cli", "radsim")


def closed_box(reflectance, exitance):
    """A 2 m cube, every face inward, emitting `exitance` W/m² and reflecting
    `reflectance`: B = E / (1 - rho) on every patch and H = B at every point
    inside (each point sees walls of radiosity B all round)."""
    return {
        "radsim": 1,
        "name": "furnace",
        "materials": {"w": {"reflectance": reflectance, "emission": {"exitance": exitance}}},
        "surfaces": [{"box": {"min": [0, 0, 0], "max": [2, 2, 2]}, "material": "w",
                      "faces": "inward"}],
        "sensors": [{"name": "probes", "points": [[1, 1, 1, 0, 0, 1], [0.5, 1.5, 0.2, 1, 0, 0]]}],
        "settings": {"max_patch_area": 0.25, "tolerance": 1e-6},
    }


def test_a_closed_box_is_e_over_one_minus_rho_and_follows_a_changed_reflectance():
    scene = radsim.Scene(closed_box(0.5, 10.0))
    sol = scene.solve(seed=1)
    b = sol.patches["radiosity"]
    assert b.shape == (len(sol.patches["area"]), 3)
    np.testing.assert_allclose(b, 10.0 / (1 - 0.5), rtol=1e-5)
    np.testing.assert_allclose(sol.sensors["probes"]["E"], 20.0, rtol=1e-5)
    assert list(sol.sensors["probes"]["status"]) == ["ok", "ok"]
    assert sol.report["energy"]["balance_rel_error"] < 1e-6

    scene.materials["w"].reflectance = 0.75
    sol2 = scene.solve(seed=1)
    np.testing.assert_allclose(sol2.patches["radiosity"], 10.0 / (1 - 0.75), rtol=1e-5)
    # The first solution is its own: unchanged by the second.
    np.testing.assert_allclose(sol.patches["radiosity"], 20.0, rtol=1e-5)


def test_the_error_estimate_holds_the_closed_box_and_can_be_left_out():
    scene = radsim.Scene(closed_box(0.5, 10.0))
    sol = scene.solve(seed=1)
    probes = sol.sensors["probes"]
    exact = 20.0 * 179  # lux: H = B = E / (1 - rho), 179 lm/W
    err = np.abs(probes["lux"] - exact)
    assert np.all(err <= probes["lux_error"])
    assert np.all(probes["lux_error"] < 1e-4 * exact)  # exact but for the solver's residual
    assert sol.report["sensors"][0]["error_estimate"]["points"] == 2
    assert sol.sensors_csv.splitlines()[0].endswith(",status,lux_error")
    off = scene.solve(seed=1, error_estimate=False)
    assert "lux_error" not in off.sensors["probes"]
    assert "error_estimate" not in off.report
    assert off.sensors_csv.splitlines()[0].endswith(",status")
    np.testing.assert_array_equal(off.sensors["probes"]["lux"], probes["lux"])


def test_a_point_luminaire_gives_i_over_d_squared_and_dims():
    # A black room: only the direct light, I cos(theta) / d^2 exactly.
    doc = {
        "radsim": 1,
        "materials": {"black": {"reflectance": 0}},
        "surfaces": [{"box": {"min": [0, 0, 0], "max": [4, 4, 3]}, "material": "black",
                      "faces": "inward"}],
        "luminaires": [{"point": {"lumens": 1000}, "position": [2, 2, 2.5], "name": "L1"}],
        "sensors": [{"name": "floor", "points": [[2, 2, 0.5, 0, 0, 1], [3, 2, 0.5, 0, 0, 1]]}],
    }
    scene = radsim.Scene(doc)
    i = 1000 / (4 * math.pi)
    expected = np.array([i / 4.0, i * 2 / 5 ** 1.5])  # d = 2; d = sqrt(5), cos = 2/sqrt(5)
    lux = scene.solve(seed=1).sensors["floor"]
    np.testing.assert_allclose(lux["lux_direct"], expected, rtol=1e-9)
    np.testing.assert_allclose(lux["lux"], expected, rtol=1e-9)
    scene.luminaires["L1"].dimming = 0.5
    np.testing.assert_allclose(scene.solve(seed=1).sensors["floor"]["lux"], expected / 2,
                               rtol=1e-9)


def test_bad_input_raises_input_error_with_the_command_lines_message(tmp_path):
    scene = radsim.Scene(closed_box(0.5, 10.0))
    scene.materials["w"].reflectance = 1.2
    with pytest.raises(radsim.InputError) as e:
        scene.solve()
    assert str(e.value) == ("<scene>: materials.w.reflectance: 1.2 is not below 1 "
                            "(reflectance must be in [0, 1))")
    with pytest.raises(radsim.InputError, match="cannot open the scene file"):
        radsim.Scene.load(tmp_path / "missing.json")
    twice = tmp_path / "twice.json"
    twice.write_text('{"radsim": 1, "radsim": 1, "surfaces": []}')
    with pytest.raises(radsim.InputError, match="appears twice"):
        radsim.Scene.load(twice)
    with pytest.raises(KeyError, match="no material 'glass'"):
        scene.materials["glass"]
    with pytest.raises(radsim.InputError, match="tolerance"):
        radsim.Scene(closed_box(0.5, 10.0)).solve(tolerance=2)
    # InputError is a ValueError, LimitError a RuntimeError: callers may catch either.
    assert issubclass(radsim.InputError, ValueError)
    assert issubclass(radsim.LimitError, RuntimeError)


def test_a_solve_short_of_its_tolerance_raises_limit_error():
    doc = closed_box(0.9, 10.0)
    doc["settings"].update({"tolerance": 1e-12, "max_iterations": 2, "solver": "jacobi"})
    with pytest.raises(radsim.LimitError, match="reached max_iterations"):
        radsim.Scene(doc).solve(seed=1)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_the_office_from_python_writes_what_the_command_line_writes(tmp_path):
    path = os.path.join(DATA, "office", "scene.json")
    scene = radsim.Scene.load(path)
    sol = scene.solve(seed=3, threads=2)
    sol.write(tmp_path / "py")
    subprocess.run([RADSIM, "solve", path, "--seed", "3", "--threads", "2", "--quiet",
                    "--out", str(tmp_path / "cli")], check=True)
    py_csv = (tmp_path / "py" / "sensors.csv").read_text()
    assert py_csv == (tmp_path / "cli" / "sensors.csv").read_text()
    assert py_csv == sol.sensors_csv
    # The arrays are the file's rows (the file's 9 digits).
    rows = read_csv(tmp_path / "py" / "sensors.csv")
    for name, arrays in sol.sensors.items():
        mine = [r for r in rows if r["set"] == name]
        assert len(mine) == len(arrays["lux"])
        for col in ("lux", "lux_direct", "lux_reflected"):
            np.testing.assert_allclose(arrays[col], [float(r[col]) for r in mine], rtol=1e-8)
        assert list(arrays["status"]) == [r["status"] for r in mine]
    with open(tmp_path / "py" / "report.json") as f:
        report = json.load(f)
    assert report["run"]["fingerprint"] == sol.report["run"]["fingerprint"]
    assert report["energy"] == sol.report["energy"]
    assert report["sensors"] == sol.report["sensors"]
    assert sol.report["reused"] == []
    assert (tmp_path / "py" / "patches.vtp").read_bytes() == (
        tmp_path / "cli" / "patches.vtp").read_bytes()
    # reuse.radsim only when asked for, then the command line's.
    assert not (tmp_path / "py" / "reuse.radsim").exists()
    sol.write(tmp_path / "py2", reuse_file=True)
    assert (tmp_path / "py2" / "reuse.radsim").read_bytes() == (
        tmp_path / "cli" / "reuse.radsim").read_bytes()


def test_the_reflectance_sweep_example_writes_its_table_and_plot(tmp_path):
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "reflectance_sweep",
        os.path.join(os.path.dirname(__file__), "..", "examples", "reflectance_sweep.py"))
    sweep = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sweep)
    assert sweep.main([os.path.join(DATA, "office", "scene.json"), "--values", "0.3,0.8",
                       "--out", str(tmp_path)]) == 0
    rows = read_csv(tmp_path / "sweep.csv")
    assert [float(r["reflectance"]) for r in rows] == [0.3, 0.8]
    # Lighter walls: more light on the desk and a more even spread.
    assert float(rows[1]["Eavg"]) > float(rows[0]["Eavg"])
    assert float(rows[1]["U0"]) > float(rows[0]["U0"])
    assert (tmp_path / "sweep.png").stat().st_size > 1000
    assert sweep.main([os.path.join(DATA, "office", "scene.json"), "--material", "nope",
                       "--out", str(tmp_path / "bad")]) == 2


def office_with_a_downlight():
    with open(os.path.join(DATA, "office", "scene.json")) as f:
        doc = json.load(f)
    doc["luminaires"] = [{"spot": {"intensity_cd": 400, "cone_deg": 40, "falloff_deg": 10},
                          "position": [3, 3.5, 2.7], "aim": [0, 0, -1], "name": "L1"}]
    return radsim.Scene(doc, os.path.join(DATA, "office", "scene.json"))


@pytest.mark.parametrize("change, reused", [
    ("wall reflectance", ["mesh", "form_factors"]),
    ("emitter flux", ["mesh", "form_factors"]),
    ("dimming", ["mesh", "form_factors"]),
    ("new sensor grid", ["mesh", "form_factors"]),
    ("rug reflects nothing", ["mesh"]),
    ("seed", ["mesh"]),
    ("desk moved", []),
    ("patch area", []),
])
def test_a_changed_scene_reuses_what_still_holds_and_answers_as_a_fresh_run(change, reused):
    scene = office_with_a_downlight()
    first = scene.solve(seed=5)
    assert first.report["reused"] == []
    seed = 5
    if change == "wall reflectance":
        scene.materials["wall"].reflectance = 0.8
    elif change == "emitter flux":
        scene.materials["luminaire"].emission = {"flux": 40}
    elif change == "dimming":
        scene.luminaires["L1"].dimming = 0.3
    elif change == "new sensor grid":
        scene.doc["sensors"].append({"name": "wall", "grid": {
            "origin": [3.99, 0.5, 0.5], "u": [0, 4, 0], "v": [0, 0, 2], "nu": 8, "nv": 4,
            "normal": [-1, 0, 0]}})
    elif change == "rug reflects nothing":
        scene.materials["rug"].reflectance = 0
    elif change == "seed":
        seed = 6
    elif change == "desk moved":
        desk = next(s for s in scene.doc["surfaces"] if s.get("material") == "desk")
        desk["box"]["min"][0] += 0.1
        desk["box"]["max"][0] += 0.1
    elif change == "patch area":
        scene.settings["max_patch_area"] = 0.08
    sol = scene.solve(seed=seed)
    assert sol.report["reused"] == reused
    fresh = radsim.Scene(scene.doc, scene.path).solve(seed=seed)
    assert fresh.report["reused"] == []
    assert sol.sensors_csv == fresh.sensors_csv
    for k in ("radiosity", "irradiance", "centroid", "area"):
        np.testing.assert_array_equal(sol.patches[k], fresh.patches[k])
    assert sol.report["energy"] == fresh.report["energy"]
    # Something did change (else the comparison above proves nothing).
    if change != "new sensor grid":
        assert not np.array_equal(sol.patches["radiosity"], first.patches["radiosity"]) or \
            len(sol.patches["area"]) != len(first.patches["area"])


def test_the_install_step_makes_radsim_importable_without_pythonpath(tmp_path):
    root = os.path.abspath(os.path.join(DATA, ".."))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONUSERBASE"] = str(tmp_path)
    out = subprocess.run(["bash", os.path.join(root, "scripts", "install-python.sh")], env=env,
                         capture_output=True, text=True, check=True).stdout.strip()
    assert out.startswith(str(tmp_path)) and out.endswith("radsim.pth")
    found = subprocess.run(["/usr/bin/python3", "-c", "import radsim; print(radsim.__file__)"],
                           env=env, cwd=tmp_path, capture_output=True, text=True, check=True)
    assert found.stdout.strip() == os.path.join(root, "build", "release", "python", "radsim",
                                                "__init__.py")
