"""radsim.ifc: IFC models through IfcOpenShell, against exact answers.

Needs IfcOpenShell (scripts/install-ifcopenshell.sh puts it in .pydeps-ifc,
which CTest adds to PYTHONPATH). Without it these tests skip, unless
RADSIM_REQUIRE_IFC is set (scripts/test.sh sets it once it is installed), so
CI cannot pass by skipping.
"""

import collections
import json
import math
import os

import numpy as np
import pytest

import radsim

try:
    import ifcopenshell
    import ifcopenshell.api
    import radsim.ifc
except ImportError as e:
    if os.environ.get("RADSIM_REQUIRE_IFC"):
        raise
    pytest.skip(f"IfcOpenShell is not installed ({e})", allow_module_level=True)

DATA = os.environ.get("RADSIM_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "data"))
DUPLEX = os.path.join(DATA, "duplex")


def write_room_ifc(path, unit="MILLIMETERS", scale=1000.0, glazed=True):
    """An IFC4 file written with IfcOpenShell's API: a room 4 x 4 x 3 m inside
    (x, y in [0, 4], z in [0, 3]), 0.2 m walls and slabs, an IfcSpace filling
    it and, when `glazed`, a window whose body is a transparent style; lengths
    in `unit` (coordinates multiplied by `scale`)."""
    m = ifcopenshell.file(schema="IFC4")
    run = ifcopenshell.api.run
    project = run("root.create_entity", m, ifc_class="IfcProject", name="Test room")
    run("unit.assign_unit", m, length={"is_metric": unit != "FEET", "raw": unit})
    model = run("context.add_context", m, context_type="Model")
    body = run("context.add_context", m, context_type="Model", context_identifier="Body",
               target_view="MODEL_VIEW", parent=model)
    site = run("root.create_entity", m, ifc_class="IfcSite", name="Site")
    building = run("root.create_entity", m, ifc_class="IfcBuilding", name="Building")
    storey = run("root.create_entity", m, ifc_class="IfcBuildingStorey", name="Level 1")
    run("aggregate.assign_object", m, relating_object=project, products=[site])
    run("aggregate.assign_object", m, relating_object=site, products=[building])
    run("aggregate.assign_object", m, relating_object=building, products=[storey])

    def block(cls, lo, hi, name):
        el = run("root.create_entity", m, ifc_class=cls, name=name)
        lo = [scale * x for x in lo]
        hi = [scale * x for x in hi]
        dx, dy = hi[0] - lo[0], hi[1] - lo[1]
        centre = m.createIfcAxis2Placement2D(m.createIfcCartesianPoint((dx / 2, dy / 2)))
        profile = m.createIfcRectangleProfileDef("AREA", None, centre, dx, dy)
        at = m.createIfcAxis2Placement3D(m.createIfcCartesianPoint(tuple(lo)))
        solid = m.createIfcExtrudedAreaSolid(profile, at, m.createIfcDirection((0.0, 0.0, 1.0)),
                                             hi[2] - lo[2])
        rep = m.createIfcShapeRepresentation(body, "Body", "SweptSolid", [solid])
        run("geometry.assign_representation", m, product=el, representation=rep)
        origin = m.createIfcAxis2Placement3D(m.createIfcCartesianPoint((0.0, 0.0, 0.0)))
        el.ObjectPlacement = m.createIfcLocalPlacement(None, origin)
        if cls == "IfcSpace":
            run("aggregate.assign_object", m, relating_object=storey, products=[el])
        else:
            run("spatial.assign_container", m, relating_structure=storey, products=[el])
        return rep

    block("IfcSlab", [-0.2, -0.2, -0.2], [4.2, 4.2, 0.0], "floor")
    block("IfcSlab", [-0.2, -0.2, 3.0], [4.2, 4.2, 3.2], "roof")
    block("IfcWall", [-0.2, -0.2, 0.0], [4.2, 0.0, 3.0], "south")
    block("IfcWall", [-0.2, 4.0, 0.0], [4.2, 4.2, 3.0], "north")
    block("IfcWall", [-0.2, 0.0, 0.0], [0.0, 4.0, 3.0], "west")
    block("IfcWall", [4.0, 0.0, 0.0], [4.2, 4.0, 3.0], "east")
    block("IfcSpace", [0.0, 0.0, 0.0], [4.0, 4.0, 3.0], "R1")
    if glazed:
        # A pane standing in the room: a thin transparent block.
        rep = block("IfcWindow", [1.0, 3.0, 1.0], [2.0, 3.02, 2.0], "pane")
        style = run("style.add_style", m, name="Glass")
        run("style.add_surface_style", m, style=style, ifc_class="IfcSurfaceStyleShading",
            attributes={"SurfaceColour": {"Name": None, "Red": 0.6, "Green": 0.7, "Blue": 0.8},
                        "Transparency": 0.9})
        run("style.assign_representation_styles", m, shape_representation=rep, styles=[style])
    m.write(str(path))


def read_obj(path):
    """{group: (vertices (n, 3), [(material, (i, j, k) 0-based)])} of an OBJ."""
    groups, verts, current, mat = {}, [], None, None
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "o":
                current = w[1]
                groups[current] = []
            elif w[0] == "v":
                verts.append([float(x) for x in w[1:4]])
            elif w[0] == "usemtl":
                mat = w[1]
            elif w[0] == "f":
                groups[current].append((mat, tuple(int(x.split("/")[0]) - 1 for x in w[1:4])))
    return np.array(verts), groups


def areas(verts, faces):
    t = verts[np.array(faces)]
    return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)


def test_a_room_written_in_millimetres_comes_out_in_metres_with_its_space_as_a_grid(tmp_path):
    write_room_ifc(tmp_path / "room.ifc")
    scene = radsim.ifc.convert(tmp_path / "room.ifc", tmp_path / "out",
                               materials={"IfcWall": {"reflectance": 0.55}})
    verts, groups = read_obj(tmp_path / "out" / "room.obj")
    # Every solid is a box of 12 triangles; their surface areas are exact.
    assert sorted(g.split("_")[0] for g in groups) == ["IfcSlab"] * 2 + ["IfcWall"] * 4 + \
        ["IfcWindow"]
    np.testing.assert_allclose(verts.min(0), [-0.2, -0.2, -0.2], atol=1e-9)
    np.testing.assert_allclose(verts.max(0), [4.2, 4.2, 3.2], atol=1e-9)

    def box_area(dx, dy, dz):
        return 2 * (dx * dy + dy * dz + dz * dx)

    exact = (2 * box_area(4.4, 4.4, 0.2) + 2 * box_area(4.4, 0.2, 3) + 2 * box_area(0.2, 4, 3)
             + box_area(1, 0.02, 1))
    assert scene.ifc_stats["area_m2"] == pytest.approx(exact, rel=1e-9)
    assert scene.ifc_stats["triangles"] == 7 * 12
    # The mapping: walls as given, slabs by default, the transparent pane as glass.
    mats = {m for g in groups.values() for m, _ in g}
    assert mats == {"IfcWall", "IfcSlab", "glass"}
    assert scene.materials["IfcWall"].reflectance == 0.55
    assert scene.materials["IfcSlab"].reflectance == radsim.ifc.DEFAULT_MATERIALS["IfcSlab"][
        "reflectance"]
    assert scene.materials["glass"].fields == radsim.ifc.GLASS

    # The space: 4 x 4 m, less 0.5 m all round, is 3 x 3 m; EN 12464-1's
    # cell for d = 3 m is 0.2 * 5^log10(3) = 0.431 m, so 7 x 7 cells of 3/7 m.
    (space,) = scene.spaces
    assert space["sensors"] == "R1" and space["storey"] == "Level 1"
    assert space["floor_area_m2"] == pytest.approx(16.0, rel=1e-9)
    assert space["spacing_m"] == pytest.approx(0.2 * 5 ** math.log10(3.0), rel=1e-12)
    (sensor_set,) = scene.doc["sensors"]
    pts = np.array(sensor_set["points"])
    centres = 0.5 + (np.arange(7) + 0.5) * 3 / 7
    expect = np.array([[x, y, 0.8, 0, 0, 1] for y in centres for x in centres])
    np.testing.assert_allclose(pts, expect, atol=1e-6)


def test_the_converted_room_is_lit_as_the_same_room_written_for_radsim(tmp_path):
    """The direct light of a point luminaire is I cos(theta) / d^2 at every
    grid point; the reflected light is that of the same room written as a
    radsim box (same interior, same reflectances) within the two runs' noise."""
    write_room_ifc(tmp_path / "room.ifc", unit="METERS", scale=1.0, glazed=False)
    rho = 0.5
    scene = radsim.ifc.load(tmp_path / "room.ifc",
                            materials={"IfcWall": {"reflectance": rho, "two_sided": True},
                                       "IfcSlab": {"reflectance": rho, "two_sided": True}})
    lamp = [2.0, 2.0, 2.9]
    scene.luminaires.append({"point": {"lumens": 1000}, "position": lamp})
    sol = scene.solve(seed=1)
    s = sol.sensors["R1"]
    d = s["position"] - np.array(lamp)
    r = np.linalg.norm(d, axis=1)
    intensity = 1000 / (4 * math.pi)  # cd
    np.testing.assert_allclose(s["lux_direct"], intensity * (-d[:, 2] / r) / r**2, rtol=1e-6)
    assert sol.report["energy"]["balance_rel_error"] < 1e-3

    plain = radsim.Scene({
        "radsim": 1, "name": "room",
        "materials": {"w": {"reflectance": rho}},
        "surfaces": [{"box": {"min": [0, 0, 0], "max": [4, 4, 3]}, "material": "w",
                      "faces": "inward"}],
        "sensors": [{"name": "R1", "points": scene.doc["sensors"][0]["points"]}],
        "luminaires": [{"point": {"lumens": 1000}, "position": lamp}]})
    ref = plain.solve(seed=2).sensors["R1"]
    np.testing.assert_allclose(ref["lux_direct"], s["lux_direct"], rtol=1e-9)
    # About 18.8 lx reflected; the two rooms' means agreed within 0.2% over three seeds.
    assert s["lux_reflected"].mean() == pytest.approx(ref["lux_reflected"].mean(), rel=0.01)


def test_the_duplex_converts_to_the_triangles_of_ifc2obj_with_its_spaces_as_grids(tmp_path):
    scene = radsim.ifc.convert(os.path.join(DUPLEX, "Duplex_A_20110907.ifc"), tmp_path)
    verts, groups = read_obj(tmp_path / "Duplex_A_20110907.obj")
    ref_verts, ref_groups = read_obj(os.path.join(DUPLEX, "duplex-a.obj"))
    # Product for product, the triangles of ifc2obj.py's OBJ (data/duplex/).
    assert sorted(groups) == sorted(ref_groups)
    for name, faces in groups.items():
        ref = ref_groups[name]
        assert len(faces) == len(ref), name
        a = verts[np.array([f for _, f in faces])]
        b = ref_verts[np.array([f for _, f in ref])]
        np.testing.assert_allclose(np.sort(a.reshape(-1, 9), axis=0),
                                   np.sort(b.reshape(-1, 9), axis=0), atol=2e-5, err_msg=name)
    # Windows and door lights with a transparent style are glass: panes of
    # about a square metre per window (24 windows), none outside windows and doors.
    glass = collections.defaultdict(float)
    for name, faces in groups.items():
        sel = [f for m, f in faces if m == "glass"]
        if sel:
            glass[name.split("_")[0]] += areas(verts, sel).sum()
    assert set(glass) == {"IfcWindow", "IfcDoor"}
    assert 10 < glass["IfcWindow"] / 2 < 60  # two faces per pane
    assert scene.ifc_stats["triangles"] == sum(len(g) for g in ref_groups.values())

    # 21 spaces; the two utility rooms are narrower than twice the border.
    assert len(scene.spaces) == 21
    empty = sorted(s["name"] for s in scene.spaces if s["sensors"] is None)
    assert empty == ["A205", "B205"]
    sets = {s["name"]: s for s in scene.doc["sensors"]}
    assert len(sets) == 19
    for space in scene.spaces:
        if space["sensors"] is None:
            continue
        pts = np.array(sets[space["sensors"]]["points"])
        assert len(pts) == space["points"] > 0
        np.testing.assert_allclose(pts[:, 2], space["floor_z"] + 0.8, atol=1e-6)
        assert space["floor_z"] < space["ceiling_z"]
    on_disk = json.loads((tmp_path / "spaces.json").read_text())
    assert on_disk["spaces"] == scene.spaces


def test_bad_ifc_input_raises_input_error_naming_the_file(tmp_path):
    missing = tmp_path / "none.ifc"
    with pytest.raises(radsim.InputError, match="none.ifc: cannot open"):
        radsim.ifc.convert(missing, tmp_path / "a")
    junk = tmp_path / "junk.ifc"
    junk.write_text("ISO-10303-21;\nHEADER;\nthis is not STEP\n")
    with pytest.raises(radsim.InputError, match="junk.ifc: not a readable IFC file"):
        radsim.ifc.convert(junk, tmp_path / "b")
    empty = tmp_path / "empty.ifc"
    m = ifcopenshell.file(schema="IFC4")
    ifcopenshell.api.run("root.create_entity", m, ifc_class="IfcProject", name="Nothing")
    m.write(str(empty))
    with pytest.raises(radsim.InputError, match="empty.ifc: no product with a body"):
        radsim.ifc.convert(empty, tmp_path / "c")
    assert not os.path.exists(tmp_path / "c" / "empty.obj")
    with pytest.raises(radsim.InputError, match="border: -1"):
        radsim.ifc.convert(empty, tmp_path / "d", border=-1)
    with pytest.raises(radsim.InputError, match="spacing"):
        radsim.ifc.convert(empty, tmp_path / "d", spacing=float("nan"))


def test_the_ifc_rooms_example_lights_each_space_and_tabulates_it(tmp_path):
    import csv
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "ifc_rooms", os.path.join(os.path.dirname(__file__), "..", "examples", "ifc_rooms.py"))
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    write_room_ifc(tmp_path / "room.ifc", glazed=False)
    assert example.main([str(tmp_path / "room.ifc"), "--lumens", "2000",
                         "--out", str(tmp_path / "out")]) == 0
    with open(tmp_path / "out" / "rooms.csv") as f:
        (row,) = list(csv.DictReader(f))
    assert row["space"] == "R1" and row["points"] == "49"
    # The table is the solution's: the same Eavg as its sensors.csv.
    with open(tmp_path / "out" / "solution" / "sensors.csv") as f:
        lux = [float(r["lux"]) for r in csv.DictReader(f)]
    assert float(row["Eavg"]) == pytest.approx(sum(lux) / len(lux), abs=0.06)
    # The scene it wrote solves from the command line as it did from Python.
    scene = radsim.Scene.load(tmp_path / "out" / "scene.json")
    assert scene.luminaires["L-R1"].point == {"lumens": 2000.0}
