"""`radsim render` from the solution a `radsim solve` left in the same
directory (pipeline/stored_solution.h): the same image as a render that
solves, and never a stale one."""

import json
import os
import subprocess

import radsim

DATA = os.environ.get("RADSIM_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "data"))
RADSIM = os.path.join(os.path.dirname(radsim.__file__), "..", "..", "cli", "radsim")
OFFICE = os.path.abspath(os.path.join(DATA, "office", "scene.json"))


def cli(*args):
    subprocess.run([RADSIM, *map(str, args), "--quiet"], check=True)


def render(scene, out, seed=3, *extra):
    cli("render", scene, "--camera", "main", "--spp", "2", "--seed", seed, "--out", out, *extra)
    with open(os.path.join(out, "main_render.json")) as f:
        rep = json.load(f)
    with open(os.path.join(out, "main.pfm"), "rb") as f:
        return rep, f.read()


def test_a_render_after_a_solve_takes_its_solution_and_makes_the_same_image(tmp_path):
    solved = tmp_path / "solved"
    cli("solve", OFFICE, "--seed", 3, "--out", solved)
    assert (solved / "solution.radsim").exists()
    rep, image = render(OFFICE, solved)
    assert rep["reused"] == ["solution"]
    fresh_rep, fresh_image = render(OFFICE, tmp_path / "fresh")
    assert fresh_rep["reused"] == []
    assert image == fresh_image
    assert rep["run"]["fingerprint"] == fresh_rep["run"]["fingerprint"]
    with open(solved / "report.json") as f:
        assert json.load(f)["run"]["fingerprint"] == rep["run"]["fingerprint"]
    # The solution from Python is the command line's, byte for byte.
    sol = radsim.Scene.load(OFFICE).solve(seed=3)
    sol.write(tmp_path / "py")
    assert (tmp_path / "py" / "solution.radsim").read_bytes() == \
        (solved / "solution.radsim").read_bytes()


def render_with_cache(scene, out, cache, seed=3):
    return render(scene, out, seed, "--cache", cache)


def test_a_named_cache_keeps_the_solution_for_renders_into_any_directory(tmp_path):
    cache = tmp_path / "cache"
    cli("solve", OFFICE, "--seed", 3, "--out", tmp_path / "solved", "--cache", cache)
    assert (cache / "solution.radsim").exists()
    assert not (tmp_path / "solved" / "solution.radsim").exists()
    rep, image = render_with_cache(OFFICE, tmp_path / "a", cache)
    assert rep["reused"] == ["solution"]
    _, fresh = render(OFFICE, tmp_path / "fresh")
    assert image == fresh
    # A render that has to solve (another seed) keeps its solution there for the next one.
    rep, first = render_with_cache(OFFICE, tmp_path / "b", cache, seed=4)
    assert rep["reused"] == []
    rep, second = render_with_cache(OFFICE, tmp_path / "c", cache, seed=4)
    assert rep["reused"] == ["solution"]
    assert first == second
    # ... and the seed-3 one is gone: a render with seed 3 solves again, to the same image.
    rep, again = render_with_cache(OFFICE, tmp_path / "d", cache)
    assert rep["reused"] == [] and again == fresh


def test_a_changed_scene_or_setting_or_a_damaged_file_is_solved_again(tmp_path):
    solved = tmp_path / "solved"
    cli("solve", OFFICE, "--seed", 3, "--out", solved)
    with open(OFFICE) as f:
        doc = json.load(f)
    doc["materials"]["wall"]["reflectance"] = 0.8
    changed = tmp_path / "changed.json"
    changed.write_text(json.dumps(doc))
    rep, image = render(changed, solved)
    assert rep["reused"] == []
    _, fresh = render(changed, tmp_path / "fresh-changed")
    assert image == fresh
    rep, _ = render(OFFICE, solved, seed=4)  # another seed: another solution
    assert rep["reused"] == []
    # A truncated file is not read.
    data = (solved / "solution.radsim").read_bytes()
    (solved / "solution.radsim").write_bytes(data[:len(data) // 2])
    rep, image = render(OFFICE, solved)
    assert rep["reused"] == []
    _, fresh = render(OFFICE, tmp_path / "fresh")
    assert image == fresh


def read_pfm(path):
    import numpy as np
    data = path.read_bytes()
    header = data.split(b"\n", 3)
    w, h = map(int, header[1].split())
    pixels = np.frombuffer(header[3], dtype="<f4").reshape(h, w, 3)
    return pixels[::-1]  # the file's rows run bottom to top


def test_a_render_from_python_is_the_command_lines(tmp_path):
    import numpy as np
    sol = radsim.Scene.load(OFFICE).solve(seed=3)
    for method in ("gather", "path", "light", "bdpt", "photon"):
        img = sol.render("main", method=method, spp=2, photons=20000)
        cli("render", OFFICE, "--camera", "main", "--spp", 2, "--seed", 3, "--method", method,
            "--photons", 20000, "--out", tmp_path / method)
        want = read_pfm(tmp_path / method / "main.pfm")
        assert img.shape == want.shape
        np.testing.assert_array_equal(img.astype(np.float32), want)
        assert img.mean() > 0
    # To a noise target, as --noise renders.
    img = sol.render("main", method="gather", spp=4, noise=0.3)
    cli("render", OFFICE, "--camera", "main", "--spp", 4, "--seed", 3, "--noise", 0.3,
        "--out", tmp_path / "noise")
    np.testing.assert_array_equal(img.astype(np.float32),
                                  read_pfm(tmp_path / "noise" / "main.pfm"))
    import pytest
    with pytest.raises(radsim.InputError, match="no such camera"):
        sol.render("nope")
    with pytest.raises(radsim.InputError, match="noise"):
        sol.render("main", noise=2)


def test_a_stored_solution_lit_by_a_luminaire_and_the_sky_renders_as_a_fresh_one(tmp_path):
    with open(OFFICE) as f:
        doc = json.load(f)
    doc["luminaires"] = [{"spot": {"intensity_cd": 400, "cone_deg": 40, "falloff_deg": 10},
                          "position": [3, 3.5, 2.7], "aim": [0, 0, -1], "name": "L1"}]
    doc["sky"] = {"type": "cie-overcast", "diffuse_horizontal_lux": 10000}
    scene = tmp_path / "lit.json"
    scene.write_text(json.dumps(doc))
    cli("solve", scene, "--seed", 3, "--out", tmp_path / "solved")
    rep, image = render(scene, tmp_path / "solved")
    assert rep["reused"] == ["solution"]
    _, fresh = render(scene, tmp_path / "fresh")
    assert image == fresh
