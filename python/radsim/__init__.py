"""radsim: radiosity lighting simulation for architecture, from Python.

The calls of interface.md ("Additions", Python)::

    import radsim
    scene = radsim.Scene.load("office/scene.json")   # or radsim.Scene(dict_like_the_json)
    sol = scene.solve(tolerance=1e-3, seed=1)        # a radsim.Solution
    sol.sensors["workplane"]["lux"]                  # NumPy array, scene order
    sol.report                                       # dict, as report.json
    scene.materials["wall"].reflectance = 0.7        # any material or luminaire field
    sol2 = scene.solve(seed=1)
    sol.write("out-dir")                             # the files `solve` writes

A Scene is the scene file's JSON document (a dict); every solve reads it
afresh with radsim's own scene reader, so a changed field is checked exactly
as in a file and a bad one raises InputError with the command line's message.
"""

import copy
import json
import os

from ._radsim import InputError, LimitError
from . import _radsim

__all__ = ["Scene", "Solution", "InputError", "LimitError", "study"]


class Entry:
    """One material or luminaire of a scene: its JSON fields as attributes.

    ``scene.materials["wall"].reflectance = 0.7`` sets the field in the scene's
    document; ``del entry.field`` removes it; ``entry.fields`` is the dict itself.
    """

    __slots__ = ("_fields", "_name")

    def __init__(self, fields, name):
        object.__setattr__(self, "_fields", fields)
        object.__setattr__(self, "_name", name)

    @property
    def fields(self):
        return self._fields

    def __getattr__(self, key):
        try:
            return self._fields[key]
        except KeyError:
            raise AttributeError(f"{self._name} has no field '{key}'") from None

    def __setattr__(self, key, value):
        self._fields[key] = value

    def __delattr__(self, key):
        try:
            del self._fields[key]
        except KeyError:
            raise AttributeError(f"{self._name} has no field '{key}'") from None

    def __repr__(self):
        return f"<{self._name} {self._fields!r}>"


class _Materials:
    """The scene's materials by name (``scene.materials["wall"]``)."""

    def __init__(self, doc):
        self._doc = doc

    def _all(self):
        return self._doc.setdefault("materials", {})

    def __getitem__(self, name):
        mats = self._all()
        if name not in mats:
            raise KeyError(f"no material '{name}' (the scene has {', '.join(mats) or 'none'})")
        return Entry(mats[name], f"material '{name}'")

    def __setitem__(self, name, fields):
        self._all()[name] = dict(fields)

    def __contains__(self, name):
        return name in self._all()

    def __iter__(self):
        return iter(self._all())

    def __len__(self):
        return len(self._all())

    def keys(self):
        return self._all().keys()


class _Luminaires:
    """The scene's luminaires, by their ``name`` or by position in the list."""

    def __init__(self, doc):
        self._doc = doc

    def _all(self):
        return self._doc.setdefault("luminaires", [])

    def __getitem__(self, key):
        lums = self._all()
        if isinstance(key, int):
            return Entry(lums[key], f"luminaires[{key}]")
        for i, l in enumerate(lums):
            if l.get("name") == key:
                return Entry(l, f"luminaire '{key}'")
        names = [l["name"] for l in lums if "name" in l]
        raise KeyError(f"no luminaire named '{key}' (named: {', '.join(names) or 'none'})")

    def __iter__(self):
        return (Entry(l, f"luminaires[{i}]") for i, l in enumerate(self._all()))

    def __len__(self):
        return len(self._all())

    def append(self, fields):
        self._all().append(dict(fields))


class Scene:
    """A scene: the JSON document of interface.md, editable in place.

    ``Scene(doc, path=None)``: ``doc`` is a dict like the scene file (copied);
    ``path`` names it in messages and is where relative ``obj`` and luminaire
    files are found (default: the working directory, named ``<scene>``).
    """

    def __init__(self, doc, path=None):
        if not isinstance(doc, dict):
            raise InputError(f"{path or '<scene>'}: a scene is a dict like the scene file's JSON")
        self.doc = copy.deepcopy(doc)
        self.path = path if path is not None else "<scene>"
        # The mesh and form factors of the last solve (pipeline/reuse.h),
        # taken by the next one wherever they still hold.
        self._cache = _radsim.Cache()

    @classmethod
    def load(cls, path):
        """Reads a scene file (the file's own errors raise InputError, as `solve` says them)."""
        path = os.fspath(path)
        try:
            with open(path, "rb") as f:
                text = f.read()
        except OSError as e:
            raise InputError(f"{path}: cannot open the scene file ({e.strerror})") from None
        # radsim's reader first: its messages, and what Python's json lets
        # pass (a key given twice) refused as the command line refuses it.
        _radsim.check(text.decode("utf-8", "replace"), path)
        return cls(json.loads(text), path)

    @property
    def materials(self):
        return _Materials(self.doc)

    @property
    def luminaires(self):
        return _Luminaires(self.doc)

    @property
    def settings(self):
        """The scene's settings dict (created empty when the file has none)."""
        return self.doc.setdefault("settings", {})

    @property
    def name(self):
        return self.doc.get("name", os.path.splitext(os.path.basename(self.path))[0])

    def text(self):
        """The document as scene-file JSON."""
        return json.dumps(self.doc, indent=1, allow_nan=True)

    def solve(self, tolerance=None, seed=None, threads=None, max_patch_area=None, solver=None,
              mesh=None, rays_per_patch=None, sensor_rays=None, refine=None, matrix_free=None,
              fix_orientation=None, error_estimate=None):
        """Solves the scene as `radsim solve` does, with its options (None: the scene's own).

        error_estimate=False skips the sensors' error estimate (a second
        solve on coarser patches; `--no-error-estimate`).

        Returns a Solution. What the last solve of this Scene computed and
        still holds is reused (the mesh while the geometry is unchanged; the
        form factors while moreover the rays, the seed and which patches emit
        and reflect are): the answer is the one a fresh solve gives, and
        ``report["reused"]`` lists what was taken. The GIL is released while it runs.
        """
        options = dict(tolerance=tolerance, seed=seed, threads=threads,
                       max_patch_area=max_patch_area, solver=solver, mesh=mesh,
                       rays_per_patch=rays_per_patch, sensor_rays=sensor_rays, refine=refine,
                       matrix_free=matrix_free, fix_orientation=fix_orientation,
                       error_estimate=error_estimate)
        return Solution(_radsim.solve(self.text(), self.path, options, self._cache))

    def forget(self):
        """Drops what later solves would reuse (the cache's memory: a copy of the mesh and matrix)."""
        self._cache.clear()

    def __repr__(self):
        return f"<radsim.Scene '{self.name}' from {self.path}>"


class Solution:
    """A solved scene: sensors, patches and the report, and the files `solve` writes."""

    def __init__(self, native):
        self._native = native
        self._sensors = None
        self._patches = None
        self._report = None

    @property
    def sensors(self):
        """Sensor set name -> dict of NumPy arrays in scene order: ``position``,
        ``normal`` (n, 3); ``E`` (n, 3) W/m²; ``lux``, ``lux_direct``,
        ``lux_reflected``; ``status`` ("ok" or "inside"); under a sky
        ``daylight_factor`` (percent; NaN where sensors.csv leaves it empty)
        and ``sky_component`` (percent of the sky's horizontal illuminance)."""
        if self._sensors is None:
            self._sensors = self._native.sensors()
        return self._sensors

    @property
    def patches(self):
        """Dict of NumPy arrays, one row per patch: ``centroid``, ``normal``,
        ``radiosity``, ``irradiance`` (n, 3); ``area`` m²; ``lux``; ``material``."""
        if self._patches is None:
            self._patches = self._native.patches()
        return self._patches

    @property
    def report(self):
        """report.json as a dict."""
        if self._report is None:
            self._report = json.loads(self._native.report_json)
        return self._report

    @property
    def sensors_csv(self):
        """sensors.csv's text."""
        return self._native.sensors_csv

    def render(self, camera, method="gather", spp=None, russian_roulette=True,
               light_selection="power", noise=None, max_spp=4096, photons=None):
        """A camera of the scene as `radsim render` renders it, with its defaults
        and the scene's seed: an (height, width, 3) NumPy array of radiance,
        W/(m²·sr), row 0 the top. ``method``: "gather" (the final gather of
        this solution), "radiosity" (its patches, flat), "path" (path tracing),
        "light" (light tracing: paths from the emitters and luminaires,
        joined to the camera), "bdpt" (bidirectional path tracing) or
        "photon" (a photon map and a final gather); the last three not for
        scenes with a sky. ``noise`` (0.02: 2%): render passes until the
        noise estimate is at most it, within ``max_spp`` samples per pixel,
        as ``--noise`` does; ``photons``: photon paths for "photon"."""
        return self._native.render(camera, method, spp or 0, russian_roulette, light_selection,
                                   noise or 0.0, max_spp, photons or 0.0)

    def write(self, out_dir, reuse_file=False):
        """Writes what `radsim solve --out OUT_DIR` writes, as a whole set;
        reuse.radsim (the mesh and form factors for a later command-line
        solve, tens to hundreds of MB) only with ``reuse_file=True``: a Scene
        keeps its own in memory, and a study's variants need none."""
        self._native.write(os.fspath(out_dir), reuse_file)


from . import study  # noqa: E402 (radsim.study.run: studies of many variants)
