"""IFC building models as radsim scenes, read through IfcOpenShell.

::

    import radsim.ifc
    scene = radsim.ifc.convert("house.ifc", "house")  # house/scene.json, house/house.obj, house/spaces.json
    scene = radsim.ifc.load("house.ifc")              # the same in a temporary folder
    for space in scene.spaces:                        # the IfcSpaces, with their sensor sets
        scene.luminaires.append({"point": {"lumens": 1000}, "position": space["luminaire_position"]})
    sol = scene.solve()
    sol.sensors[scene.spaces[0]["sensors"]]["lux"]

What becomes what:

- Every product with a body, but spaces, openings and other non-physical
  elements (``SKIPPED``), becomes triangles of the OBJ: IfcOpenShell's
  triangulation in world coordinates and metres, whatever the file's unit,
  one ``o`` group per product named ``<class>_<id>`` (as
  ``data/duplex/ifc2obj.py`` writes them).
- Each face takes the first of: ``materials[style name]`` (the IFC surface
  style of the face); ``glass`` where the style is transparent (transparency
  of at least 0.5) on a product that holds panes (``GLAZED``); the first key
  of ``materials`` and then of ``DEFAULT_MATERIALS`` whose IFC class the
  product is an instance of (``"IfcWall"`` serves IfcWallStandardCase too).
  The key that matched is the radsim material's name.
- Each IfcSpace with a floor becomes a sensor set: points on a work plane
  ``workplane_height`` above the space's lowest face, ``border`` in from its
  outline, facing up, on the grid of EN 12464-1:2021, 5.4 (cell size
  p = 0.2 * 5^log10(d), d the longer side, p at most 10 m; a point at the
  centre of each cell) unless ``spacing`` is given.

Every default material is two-sided: the windings of exported IFC bodies
cannot be trusted (the Duplex's ceilings are inside out, data/duplex/README.md),
and two-sided surfaces make that harmless for closed solids.
"""

import json
import math
import os
import tempfile

import numpy as np

from . import InputError, Scene

__all__ = ["convert", "load", "DEFAULT_MATERIALS", "GLASS", "SKIPPED", "GLAZED",
           "grid_spacing"]

# Not surfaces that light meets: volumes, voids and annotations.
SKIPPED = ("IfcSpace", "IfcOpeningElement", "IfcVirtualElement", "IfcExternalSpatialElement",
           "IfcSpatialZone", "IfcAnnotation", "IfcGrid")

# Products whose transparent faces are panes.
GLAZED = ("IfcWindow", "IfcDoor", "IfcCurtainWall", "IfcPlate", "IfcRoof", "IfcMember")


def _grey(rho):
    return {"reflectance": rho, "two_sided": True}


# Diffuse reflectances within EN 12464-1:2021, 4.3's useful ranges (ceilings
# 0.7-0.9, walls 0.5-0.8, floors 0.2-0.4, major objects 0.2-0.7). IfcSlab is
# taken as a floor, IfcCovering as a ceiling (the common case). First match
# wins, so a class comes before its supertypes; IfcProduct catches the rest.
DEFAULT_MATERIALS = {
    "IfcCovering": _grey(0.7),
    "IfcWall": _grey(0.6),
    "IfcCurtainWall": _grey(0.5),
    "IfcColumn": _grey(0.6),
    "IfcBeam": _grey(0.6),
    "IfcSlab": _grey(0.3),
    "IfcRoof": _grey(0.3),
    "IfcFooting": _grey(0.3),
    "IfcStair": _grey(0.3),
    "IfcStairFlight": _grey(0.3),
    "IfcRamp": _grey(0.3),
    "IfcRampFlight": _grey(0.3),
    "IfcDoor": _grey(0.4),
    "IfcWindow": _grey(0.5),
    "IfcRailing": _grey(0.5),
    "IfcMember": _grey(0.5),
    "IfcPlate": _grey(0.5),
    "IfcFurnishingElement": _grey(0.4),
    "IfcProduct": _grey(0.5),
}

# Clear double glazing: normal transmittance 0.8 with clear glass's angular
# dependence (core/glazing.h), 8% reflected.
GLASS = {"reflectance": 0.08, "transmittance": 0.8, "glazing": "clear", "two_sided": True}


def grid_spacing(longer_side):
    """EN 12464-1:2021, 5.4: the grid's cell size p = 0.2 * 5^log10(d) for an
    area whose longer side is d metres, at most 10 m."""
    d = max(float(longer_side), 1e-9)
    return min(0.2 * 5.0 ** math.log10(d), 10.0)


def _ifcopenshell():
    try:
        import ifcopenshell
        import ifcopenshell.geom
        import ifcopenshell.util.element
    except ImportError as e:
        raise ImportError(
            f"radsim.ifc needs IfcOpenShell ({e}): run `bash scripts/install-ifcopenshell.sh` "
            "and put the .pydeps-ifc folder it prints on PYTHONPATH") from None
    return ifcopenshell


def _set_name(text, taken):
    """A sensor-set name (no commas, quotes, slashes or control characters;
    core/scene_reader.cpp) made from an IFC name, unique among `taken`."""
    name = "".join(c if c.isalnum() or c in "-_." else "-" for c in text.strip())
    name = "-".join(p for p in name.split("-") if p)[:100] or "space"
    unique, k = name, 2
    while unique in taken:
        unique, k = f"{name}-{k}", k + 1
    taken.add(unique)
    return unique


def _space_sensors(verts, faces, workplane_height, border, spacing):
    """The work-plane points of one IfcSpace body: (points (n, 3), floor outline
    area m², floor z, spacing used) or None where it has no floor."""
    # Shapely 1.8 (Debian 12) and 2.x alike.
    from shapely.geometry import Point, Polygon
    from shapely.ops import unary_union
    from shapely.prepared import prep

    if len(faces) == 0:
        return None
    z0 = verts[:, 2].min()
    tris = verts[faces]
    floor = tris[np.all(tris[:, :, 2] < z0 + 1e-3, axis=1)]
    polys = [Polygon(t[:, :2]) for t in floor]
    polys = [p for p in polys if p.area > 1e-10]
    if not polys:
        return None
    outline = unary_union(polys)
    inner = outline.buffer(-border) if border > 0 else outline
    if inner.is_empty:
        return None
    x0, y0, x1, y1 = inner.bounds
    p = spacing if spacing else grid_spacing(max(x1 - x0, y1 - y0))
    nx, ny = max(1, math.ceil((x1 - x0) / p - 1e-9)), max(1, math.ceil((y1 - y0) / p - 1e-9))
    xs = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    ys = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
    gx, gy = np.meshgrid(xs, ys)  # row j = y, scene order: x fastest
    gx, gy = gx.ravel(), gy.ravel()
    test = prep(inner)
    inside = np.array([test.contains(Point(x, y)) for x, y in zip(gx, gy)], dtype=bool)
    if not inside.any():
        c = inner.representative_point()
        gx, gy, inside = np.array([c.x]), np.array([c.y]), np.array([True])
    z = np.full(int(inside.sum()), z0 + workplane_height)
    return np.column_stack([gx[inside], gy[inside], z]), outline.area, z0, p


def _material_for(element, style, user, glass):
    """The radsim material name for a face (see the module's docstring)."""
    if style is not None and style.name in user:
        return style.name
    if glass and style is not None and any(element.is_a(k) for k in GLAZED):
        t = style.transparency
        if t == t and t >= 0.5:  # NaN: the style says nothing
            return "glass"
    for table in (user, DEFAULT_MATERIALS):
        for key in table:
            if key.startswith("Ifc") and element.is_a(key):
                return key
    return "IfcProduct"


def convert(ifc_path, out_dir, materials=None, glass=True, workplane_height=0.8, border=0.5,
            spacing=None, settings=None):
    """Converts an IFC file into a radsim scene in `out_dir` (scene.json, the
    OBJ, spaces.json) and returns it as a radsim.Scene with ``spaces``.

    materials: IFC class or surface-style name -> radsim material fields,
    tried before DEFAULT_MATERIALS; glass: transparent panes become GLASS;
    workplane_height, border, spacing (None: EN 12464-1's) in metres place the
    sensor points of each IfcSpace; settings: the scene's "settings".
    An unreadable file, or one with no product to light, raises InputError.
    """
    ifcopenshell = _ifcopenshell()
    import ifcopenshell.util.element as ue

    ifc_path = os.fspath(ifc_path)
    user = dict(materials or {})
    for key, fields in user.items():
        if not isinstance(fields, dict):
            raise InputError(f"materials['{key}']: must be a dict of material fields")
    for what, v in (("workplane_height", workplane_height), ("border", border)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise InputError(f"{what}: {v!r} is not a length of 0 or more")
    if spacing is not None and not (isinstance(spacing, (int, float)) and spacing > 0
                                    and math.isfinite(spacing)):
        raise InputError(f"spacing: {spacing!r} is not a positive length")
    if not os.path.isfile(ifc_path):
        raise InputError(f"{ifc_path}: cannot open the IFC file (no such file)")
    try:
        model = ifcopenshell.open(ifc_path)
    except Exception as e:  # IfcOpenShell's parser raises several kinds
        why = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise InputError(f"{ifc_path}: not a readable IFC file ({why})") from None

    geo = ifcopenshell.geom.settings()
    geo.set("use-world-coords", True)
    it = ifcopenshell.geom.iterator(geo, model, max(1, min(2, os.cpu_count() or 1)))

    stem = os.path.splitext(os.path.basename(ifc_path))[0] or "model"
    os.makedirs(out_dir, exist_ok=True)
    obj_name = stem + ".obj"
    obj_tmp = os.path.join(out_dir, obj_name + ".tmp")
    used, spaces, taken = set(), [], set()
    triangles, area, base = 0, 0.0, 1
    with open(obj_tmp, "w") as out:
        out.write(f"# {os.path.basename(ifc_path)} through IfcOpenShell {ifcopenshell.version} "
                  "(radsim.ifc): metres, z up\n")
        if it.initialize():
            while True:
                shape = it.get()
                element = model.by_id(shape.id)
                g = shape.geometry
                v = np.asarray(g.verts, dtype=float).reshape(-1, 3)
                f = np.asarray(g.faces, dtype=np.int64).reshape(-1, 3)
                if element.is_a("IfcSpace"):
                    spaces.append((element, v, f))
                elif len(f) and not any(element.is_a(k) for k in SKIPPED):
                    styles = list(g.materials)
                    ids = np.asarray(g.material_ids, dtype=np.int64)
                    names = [_material_for(element, s, user, glass) for s in styles]
                    default = _material_for(element, None, user, glass)
                    face_mat = np.array([names[i] if 0 <= i < len(names) else default
                                         for i in ids] if len(ids) == len(f)
                                        else [default] * len(f))
                    out.write(f"o {element.is_a()}_{shape.id}\n")
                    out.write("".join(f"v {p[0]:.6f} {p[1]:.6f} {p[2]:.6f}\n" for p in v))
                    for name in dict.fromkeys(face_mat):
                        used.add(name)
                        out.write(f"usemtl {name}\n")
                        sel = f[face_mat == name] + base
                        out.write("".join(f"f {a} {b} {c}\n" for a, b, c in sel))
                    tri = v[f]
                    area += 0.5 * np.linalg.norm(
                        np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
                    base += len(v)
                    triangles += len(f)
                if not it.next():
                    break
    if triangles == 0:
        os.remove(obj_tmp)
        raise InputError(f"{ifc_path}: no product with a body to light "
                         f"(only {', '.join(sorted({e.is_a() for e, _, _ in spaces})) or 'nothing'})")
    os.replace(obj_tmp, os.path.join(out_dir, obj_name))

    sensor_sets, space_info = [], []
    for element, v, f in sorted(spaces, key=lambda s: (s[0].Name or "", s[0].id())):
        found = _space_sensors(v, f, workplane_height, border, spacing)
        container = ue.get_container(element) or ue.get_aggregate(element)
        info = {"ifc_id": element.id(), "name": element.Name, "long_name": element.LongName,
                "storey": getattr(container, "Name", None), "sensors": None, "points": 0}
        if len(v):
            lo, hi = v.min(0), v.max(0)
            info["floor_z"] = float(lo[2])
            info["ceiling_z"] = float(hi[2])
        if found is not None:
            pts, floor_area, z0, p = found
            label = " ".join(str(s) for s in (element.Name, element.LongName) if s)
            name = _set_name(label or f"space-{element.id()}", taken)
            normal = [0.0, 0.0, 1.0]
            sensor_sets.append({"name": name,
                                "points": [[round(float(x), 6) for x in q] + normal for q in pts]})
            cx, cy = pts[:, 0].mean(), pts[:, 1].mean()
            info.update(sensors=name, points=len(pts), floor_area_m2=float(floor_area),
                        floor_z=float(z0), spacing_m=float(p),
                        centre=[float(cx), float(cy), float(z0 + workplane_height)],
                        luminaire_position=[float(cx), float(cy), info["ceiling_z"] - 0.05])
        space_info.append(info)

    mats = {}
    for name in sorted(used):
        if name in user:
            mats[name] = user[name]
        elif name == "glass":
            mats[name] = dict(GLASS)
        else:
            mats[name] = dict(DEFAULT_MATERIALS[name])
    project = model.by_type("IfcProject")
    title = (project[0].Name if project and project[0].Name else stem)
    doc = {"radsim": 1, "name": _set_name(title, set()), "units": "m",
           "comment": f"from {os.path.basename(ifc_path)} by radsim.ifc ({triangles} triangles, "
                      f"{area:.1f} m², {len(space_info)} spaces)",
           "materials": mats, "surfaces": [{"obj": obj_name}]}
    if sensor_sets:
        doc["sensors"] = sensor_sets
    if settings:
        doc["settings"] = dict(settings)
    stats = {"triangles": triangles, "area_m2": area, "spaces": len(space_info),
             "sensor_sets": len(sensor_sets), "materials": sorted(used)}
    scene_path = os.path.join(out_dir, "scene.json")
    for path, content in ((os.path.join(out_dir, "spaces.json"),
                           {"stats": stats, "spaces": space_info}), (scene_path, doc)):
        with open(path + ".tmp", "w") as out:
            json.dump(content, out, indent=1)
        os.replace(path + ".tmp", path)
    scene = Scene.load(scene_path)
    scene.spaces = space_info
    scene.ifc_stats = stats
    return scene


def load(ifc_path, **options):
    """convert() into a temporary folder that lives as long as the Scene."""
    folder = tempfile.TemporaryDirectory(prefix="radsim-ifc-")
    scene = convert(ifc_path, folder.name, **options)
    scene._ifc_folder = folder
    return scene
