"""`radsim solve` of a changed scene into the directory (or --cache) of an
earlier solve takes what still holds from its reuse.radsim
(pipeline/reuse_file.h): the answer of a fresh solve, byte for byte, and
never a stale one."""

import json
import os
import subprocess

import radsim

DATA = os.environ.get("RADSIM_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "data"))
RADSIM = os.path.join(os.path.dirname(radsim.__file__), "..", "..", "cli", "radsim")
OFFICE = os.path.abspath(os.path.join(DATA, "office", "scene.json"))


def office(tmp_path, name, change=None):
    with open(OFFICE) as f:
        doc = json.load(f)
    if change:
        change(doc)
    # The OBJ and luminaire files the office names are found from its own folder.
    for s in doc["surfaces"]:
        if "obj" in s:
            s["obj"] = os.path.join(os.path.dirname(OFFICE), s["obj"])
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(doc))
    return path


def solve(scene, out, *extra):
    subprocess.run([RADSIM, "solve", scene, "--seed", "3", "--out", out, "--quiet",
                    *map(str, extra)], check=True)
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f)


def same_answer(a, b):
    for name in ("sensors.csv", "patches.vtp"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def lighter_walls(doc):
    doc["materials"]["wall"]["reflectance"] = 0.8


def test_a_new_reflectance_is_solved_on_the_kept_form_factors(tmp_path):
    kept = tmp_path / "kept"
    first = solve(office(tmp_path, "base"), kept)
    assert first["reused"] == []
    assert (kept / "reuse.radsim").exists()
    changed = office(tmp_path, "light", lighter_walls)
    rep = solve(changed, kept)
    assert rep["reused"] == ["mesh", "form_factors"]
    fresh = tmp_path / "fresh"
    fresh_rep = solve(changed, fresh)
    assert fresh_rep["reused"] == []
    same_answer(kept, fresh)
    assert rep["form_factors"] == fresh_rep["form_factors"]
    assert rep["energy"] == fresh_rep["energy"]
    # The kept file is this run's now: a third solve of the same scene reuses it too.
    assert solve(changed, kept)["reused"] == ["mesh", "form_factors"]
    same_answer(kept, fresh)


def test_another_seed_keeps_the_mesh_and_moved_geometry_keeps_nothing(tmp_path):
    kept = tmp_path / "kept"
    solve(office(tmp_path, "base"), kept)
    subprocess.run([RADSIM, "solve", office(tmp_path, "base"), "--seed", "4", "--out", kept,
                    "--quiet"], check=True)
    with open(kept / "report.json") as f:
        assert json.load(f)["reused"] == ["mesh"]

    def moved(doc):
        doc["surfaces"].append({"box": {"min": [0.5, 0.5, 0], "max": [0.9, 0.9, 0.4]},
                                "material": "wall"})
    changed = office(tmp_path, "moved", moved)
    assert solve(changed, kept)["reused"] == []
    solve(changed, tmp_path / "fresh")
    same_answer(kept, tmp_path / "fresh")


def test_a_damaged_reuse_file_is_not_read(tmp_path):
    kept = tmp_path / "kept"
    solve(office(tmp_path, "base"), kept)
    data = bytearray((kept / "reuse.radsim").read_bytes())
    data[len(data) // 2] ^= 0x40  # one bit of the form factors or the mesh
    (kept / "reuse.radsim").write_bytes(bytes(data))
    changed = office(tmp_path, "light", lighter_walls)
    assert solve(changed, kept)["reused"] == []
    (kept / "reuse.radsim").write_bytes(bytes(data[:len(data) // 3]))  # truncated
    assert solve(changed, kept)["reused"] == []
    solve(changed, tmp_path / "fresh")
    same_answer(kept, tmp_path / "fresh")


def test_a_named_cache_serves_solves_into_other_directories(tmp_path):
    cache = tmp_path / "cache"
    solve(office(tmp_path, "base"), tmp_path / "a", "--cache", cache)
    assert (cache / "reuse.radsim").exists() and not (tmp_path / "a" / "reuse.radsim").exists()
    changed = office(tmp_path, "light", lighter_walls)
    assert solve(changed, tmp_path / "b", "--cache", cache)["reused"] == ["mesh", "form_factors"]
    solve(changed, tmp_path / "fresh")
    same_answer(tmp_path / "b", tmp_path / "fresh")


def test_reuse_holds_with_fix_orientation_which_repairs_the_scene_first(tmp_path):
    # The key is the repaired scene's mesh: the same scene and seed repair alike.
    def one_sided_inside_out(doc):
        # The office's floor turned to face down: --fix-orientation reverses it.
        for s in doc["surfaces"]:
            if s.get("material") == "floor" and "polygon" in s:
                s["polygon"] = s["polygon"][::-1]
    base = office(tmp_path, "flipped", one_sided_inside_out)
    kept = tmp_path / "kept"
    first = solve(base, kept, "--fix-orientation")
    assert first["reused"] == []

    def flipped_and_lighter(doc):
        one_sided_inside_out(doc)
        lighter_walls(doc)
    changed = office(tmp_path, "flipped-light", flipped_and_lighter)
    rep = solve(changed, kept, "--fix-orientation")
    assert rep["reused"] == ["mesh", "form_factors"]
    solve(changed, tmp_path / "fresh", "--fix-orientation")
    same_answer(kept, tmp_path / "fresh")
