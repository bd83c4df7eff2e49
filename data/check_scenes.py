#!/usr/bin/env python3
"""Sanity checks for the bundled scenes, independent of radsim itself.

    python3 data/check_scenes.py [SCENE.json ...]   (default: data/*/scene.json)

For each scene: the JSON parses; materials are in range and every reference
resolves; every polygon and OBJ face is planar and non-degenerate; an estimate
of the patch count at the scene's max_patch_area; the emitted power; and an
orientation test by ray casting: from every sensor point and camera eye, rays
in all directions must hit only the FRONT of one-sided surfaces (a back-face
hit means a face wound the wrong way, or a probe inside a solid). Rays that
hit nothing leave through an opening. Each emitter is also probed along its
normal: the first thing behind it (the ceiling) and in front of it.

Pure Python 3, no dependencies. Exit status 1 when a check fails.
"""
import json, math, os, sys, glob

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def add(a, b): return (a[0] + b[0], a[1] + b[1], a[2] + b[2])
def mul(a, s): return (a[0] * s, a[1] * s, a[2] * s)
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def length(a): return math.sqrt(dot(a, a))
def unit(a):
    l = length(a)
    return mul(a, 1.0 / l) if l > 0 else (0.0, 0.0, 0.0)


def newell(p):
    n = (0.0, 0.0, 0.0)
    for i in range(len(p)):
        n = add(n, cross(p[i], p[(i + 1) % len(p)]))
    return n


def triangulate(p, n):
    """Ear clipping in the polygon's plane; works for simple non-convex polygons."""
    ax = max(range(3), key=lambda k: abs(n[k]))
    i1, i2 = (ax + 1) % 3, (ax + 2) % 3
    q = [(v[i1], v[i2]) for v in p]
    if n[ax] < 0:
        i1, i2 = i2, i1
        q = [(v[i1], v[i2]) for v in p]
    idx = list(range(len(p)))
    tris = []

    def area2(a, b, c): return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    guard = 0
    while len(idx) > 3 and guard < 10000:
        guard += 1
        for k in range(len(idx)):
            a, b, c = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            if area2(q[a], q[b], q[c]) <= 0:
                continue
            if any(area2(q[a], q[b], q[m]) >= 0 and area2(q[b], q[c], q[m]) >= 0 and area2(q[c], q[a], q[m]) >= 0
                   for m in idx if m not in (a, b, c)):
                continue
            tris.append((p[a], p[b], p[c]))
            idx.pop(k)
            break
        else:
            break
    if len(idx) == 3:
        tris.append(tuple(p[i] for i in idx))
    return tris


def segments_cross(p):
    n = newell(p)
    ax = max(range(3), key=lambda k: abs(n[k]))
    i1, i2 = (ax + 1) % 3, (ax + 2) % 3
    q = [(v[i1], v[i2]) for v in p]
    m = len(q)

    def o(a, b, c): return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    for i in range(m):
        for j in range(i + 1, m):
            if j == i + 1 or (i == 0 and j == m - 1):
                continue
            a, a2, c, c2 = q[i], q[(i + 1) % m], q[j], q[(j + 1) % m]
            d1, d2, d3, d4 = o(a, a2, c), o(a, a2, c2), o(c, c2, a), o(c, c2, a2)
            if d1 * d2 < 0 and d3 * d4 < 0:
                return True
    return False


class Face:
    __slots__ = ("pts", "mat", "src", "normal", "area")

    def __init__(self, pts, mat, src):
        self.pts, self.mat, self.src = pts, mat, src
        n = newell(pts)
        self.area = 0.5 * length(n)
        self.normal = unit(n)


def rotation(deg):
    ax, ay, az = (math.radians(d) for d in deg)
    cx, sx, cy, sy, cz, sz = math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay), math.cos(az), math.sin(az)
    return [[cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx],
            [sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx],
            [-sy, cy * sx, cy * cx]]


def make_transform(t, u):
    s = t.get("scale", 1.0) if t else 1.0
    r = rotation(t.get("rotate_deg", [0, 0, 0])) if t else rotation([0, 0, 0])
    tr = [c * u for c in t.get("translate", [0, 0, 0])] if t else [0, 0, 0]

    def f(p):
        p = [c * u * s for c in p]
        return tuple(sum(r[i][k] * p[k] for k in range(3)) + tr[i] for i in range(3))
    return f


def load(path, errors):
    base = os.path.dirname(path)
    sc = json.load(open(path))
    u = UNITS[sc.get("units", "m")]
    mats = sc.get("materials", {})
    for name, m in mats.items():
        r = m.get("reflectance", 0)
        for v in (r if isinstance(r, list) else [r]):
            if not (0 <= v < 1):
                errors.append("materials.%s.reflectance %s not in [0, 1)" % (name, v))
        e = {k: v for k, v in m.get("emission", {}).items() if k != "per_surface"}
        if len(e) > 1:
            errors.append("materials.%s.emission has %d kinds" % (name, len(e)))
    faces = []
    for si, s in enumerate(sc["surfaces"]):
        tf = make_transform(s.get("transform"), u)
        if "obj" in s:
            fn = os.path.join(base, s["obj"])
            verts, cur, line_no = [], s.get("material"), 0
            for line in open(fn):
                line_no += 1
                p = line.split()
                if not p or p[0].startswith("#"):
                    continue
                if p[0] == "v":
                    verts.append(tf([float(x) for x in p[1:4]]))
                elif p[0] == "usemtl":
                    cur = p[1]
                elif p[0] == "f":
                    ids = [int(x.split("/")[0]) for x in p[1:]]
                    pts = [verts[i - 1 if i > 0 else len(verts) + i] for i in ids]
                    if cur not in mats:
                        errors.append("%s:%d: material %r not defined" % (s["obj"], line_no, cur))
                    faces.append(Face(pts, cur, "%s:%d" % (s["obj"], line_no)))
        elif "polygon" in s:
            pts = [tf(p) for p in s["polygon"]]
            if s.get("material") not in mats:
                errors.append("surfaces[%d].material %r not defined" % (si, s.get("material")))
            if len(pts) < 3 or segments_cross(pts):
                errors.append("surfaces[%d].polygon is not a simple polygon" % si)
            faces.append(Face(pts, s["material"], "surfaces[%d]" % si))
        elif "box" in s:
            lo, hi = s["box"]["min"], s["box"]["max"]
            c = [(lo[0], lo[1], lo[2]), (hi[0], lo[1], lo[2]), (hi[0], hi[1], lo[2]), (lo[0], hi[1], lo[2]),
                 (lo[0], lo[1], hi[2]), (hi[0], lo[1], hi[2]), (hi[0], hi[1], hi[2]), (lo[0], hi[1], hi[2])]
            quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 4, 7, 3)]  # outward
            inward = s.get("faces", "outward") == "inward"
            if s.get("material") not in mats:
                errors.append("surfaces[%d].material %r not defined" % (si, s.get("material")))
            for k, q in enumerate(quads):
                pts = [tf(c[i]) for i in (reversed(q) if inward else q)]
                faces.append(Face(pts, s["material"], "surfaces[%d] face %d" % (si, k)))
    for f in faces:
        size = max(length(sub(p, f.pts[0])) for p in f.pts)
        if f.area <= 1e-12 * size * size:
            errors.append("%s: degenerate face" % f.src)
            continue
        off = max(abs(dot(sub(p, f.pts[0]), f.normal)) for p in f.pts)
        if off > 1e-6 * size:
            errors.append("%s: not planar (%.3g m off)" % (f.src, off))
    return sc, u, mats, faces


# ---------------------------------------------------------------- ray casting
class BVH:
    def __init__(self, tris):
        self.tris = tris  # (a, e1, e2, face)
        self.nodes = []
        cents = [add(t[0], mul(add(t[1], t[2]), 1 / 3.0)) for t in tris]
        self.order = list(range(len(tris)))
        self._build(0, len(tris), cents)

    def _bounds(self, lo, hi):
        mn, mx = [1e300] * 3, [-1e300] * 3
        for i in self.order[lo:hi]:
            a, e1, e2, _ = self.tris[i]
            for p in (a, add(a, e1), add(a, e2)):
                for k in range(3):
                    mn[k] = min(mn[k], p[k]); mx[k] = max(mx[k], p[k])
        return mn, mx

    def _build(self, lo, hi, cents):
        mn, mx = self._bounds(lo, hi)
        node = [mn, mx, lo, hi, -1, -1]
        self.nodes.append(node)
        ni = len(self.nodes) - 1
        if hi - lo <= 6:
            return ni
        ext = [mx[k] - mn[k] for k in range(3)]
        ax = ext.index(max(ext))
        part = sorted(self.order[lo:hi], key=lambda i: cents[i][ax])
        self.order[lo:hi] = part
        mid = (lo + hi) // 2
        node[4] = self._build(lo, mid, cents)
        node[5] = self._build(mid, hi, cents)
        return ni

    def hit(self, o, d, tmin=1e-7):
        inv = tuple(1.0 / c if c != 0 else 1e300 for c in d)
        best_t, best = 1e300, None
        stack = [0]
        nodes, tris, order = self.nodes, self.tris, self.order
        while stack:
            mn, mx, lo, hi, l, r = nodes[stack.pop()]
            t0, t1 = tmin, best_t
            ok = True
            for k in range(3):
                ta = (mn[k] - o[k]) * inv[k]
                tb = (mx[k] - o[k]) * inv[k]
                if ta > tb:
                    ta, tb = tb, ta
                if ta > t0: t0 = ta
                if tb < t1: t1 = tb
                if t0 > t1:
                    ok = False
                    break
            if not ok:
                continue
            if l < 0:
                for i in order[lo:hi]:
                    a, e1, e2, face = tris[i]
                    pv = cross(d, e2)
                    det = dot(e1, pv)
                    if abs(det) < 1e-18:
                        continue
                    inv_det = 1.0 / det
                    tv = sub(o, a)
                    uu = dot(tv, pv) * inv_det
                    if uu < 0 or uu > 1:
                        continue
                    qv = cross(tv, e1)
                    vv = dot(d, qv) * inv_det
                    if vv < 0 or uu + vv > 1:
                        continue
                    t = dot(e2, qv) * inv_det
                    if tmin < t < best_t:
                        best_t, best = t, face
            else:
                stack.append(l)
                stack.append(r)
        return best_t, best


def sphere_dirs(n):
    g = math.pi * (3 - math.sqrt(5))
    out = []
    for i in range(n):
        z = 1 - 2 * (i + 0.5) / n
        r = math.sqrt(max(0.0, 1 - z * z))
        out.append((r * math.cos(g * i + 0.3), r * math.sin(g * i + 0.3), z))
    return out


def check(path, nrays):
    errors = []
    sc, u, mats, faces = load(path, errors)
    name = sc.get("name", path)
    st = sc.get("settings", {})
    mpa = st.get("max_patch_area", 0.05)
    area = sum(f.area for f in faces)
    est = sum(max(1, math.ceil(f.area / mpa)) for f in faces)
    print("== %s (%s): %d input faces, %.2f m², max_patch_area %g m² -> >= %d patches"
          % (name, path, len(faces), area, mpa, est))
    # emission
    mat_area = {}
    for f in faces:
        mat_area[f.mat] = mat_area.get(f.mat, 0.0) + f.area
    for mname, m in mats.items():
        e = m.get("emission")
        if not e:
            continue
        a = mat_area.get(mname, 0.0)
        k, v = next((k, v) for k, v in e.items() if k != "per_surface")
        v = v if isinstance(v, list) else [v] * 3
        if k == "lumens":  # the spec's photometric convention: 179 lm/W, white
            k, v = "flux", [x / 179 for x in v]
        if e.get("per_surface"):
            print("   emitter %-10s %s %s per surface (each polygon or OBJ group): %.4f m² in all"
                  % (mname, k, [round(x, 4) for x in v], a))
            continue
        M = [x * math.pi for x in v] if k == "radiance" else (v if k == "exitance" else [x / a for x in v])
        phi = [x * a for x in M]
        lm = 179 * (0.265 * phi[0] + 0.670 * phi[1] + 0.065 * phi[2])
        print("   emitter %-10s %s %s: area %.4f m², exitance %s W/m², flux %s W (%.0f lm by 179 lm/W)"
              % (mname, k, v, a, [round(x, 3) for x in M], [round(x, 4) for x in phi], lm))
    tris = []
    for f in faces:
        for t in triangulate(f.pts, f.normal):
            tris.append((t[0], sub(t[1], t[0]), sub(t[2], t[0]), f))
    bvh = BVH(tris)
    dirs = sphere_dirs(nrays)
    origins = []
    for s in sc.get("sensors", []):
        if "points" in s:
            for i, p in enumerate(s["points"]):
                origins.append(("%s[%d]" % (s["name"], i), mul(p[:3], u)))
        else:
            g = s["grid"]
            for j in range(g["nv"]):
                for i in range(g["nu"]):
                    p = [g["origin"][k] + (i + 0.5) / g["nu"] * g["u"][k] + (j + 0.5) / g["nv"] * g["v"][k]
                         for k in range(3)]
                    origins.append(("%s[%d]" % (s["name"], j * g["nu"] + i), mul(p, u)))
    for cn, c in sc.get("cameras", {}).items():
        origins.append(("camera %s eye" % cn, mul(c["eye"], u)))
    back_total, escaped, inside = 0, 0, []
    bad_faces = {}
    for label, o in origins:
        back = 0
        for d in dirs:
            t, f = bvh.hit(o, d)
            if f is None:
                escaped += 1
                continue
            if dot(f.normal, d) > 0 and not mats.get(f.mat, {}).get("two_sided", False):
                back += 1
                bad_faces[f.src] = bad_faces.get(f.src, 0) + 1
        if back:
            inside.append((label, back))
        back_total += back
    print("   orientation: %d origins x %d rays: %d back-face hits, %d rays escaped"
          % (len(origins), nrays, back_total, escaped))
    solid = [x for x in inside if x[1] >= 0.25 * nrays]
    stray = [x for x in inside if x[1] < 0.25 * nrays]
    if solid:
        print("     %d origins see back faces in >= 1/4 of all directions: probably inside a solid: %s"
              % (len(solid), " ".join(l for l, _ in solid[:40]) + (" ..." if len(solid) > 40 else "")))
    for label, b in stray[:20]:
        print("     STRAY back faces seen from %s: %d of %d rays (a face wound the wrong way?)" % (label, b, nrays))
    for src, c in sorted(bad_faces.items(), key=lambda x: -x[1])[:10]:
        print("     back side hit: %s (%d)" % (src, c))
    # emitters: what lies directly behind and in front
    for f in faces:
        if "emission" not in mats.get(f.mat, {}):
            continue
        c = mul(add(add(f.pts[0], f.pts[1]), add(f.pts[2], f.pts[-1] if len(f.pts) > 3 else f.pts[0])),
                0.25 if len(f.pts) > 3 else 1 / 3.0)
        tb, fb = bvh.hit(c, mul(f.normal, -1), 1e-9)
        tf_, ff = bvh.hit(c, f.normal, 1e-9)
        def what(t, g): return "nothing" if g is None else "%s at %.4f m" % (g.src, t)
        print("   emitter %s: front %s; behind it: %s; in front: %s"
              % (f.src, tuple(round(x, 3) for x in f.normal), what(tb, fb), what(tf_, ff)))
    for e in errors:
        print("   ERROR", e)
    return errors, len(stray)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    nrays = 64
    for a in sys.argv[1:]:
        if a.startswith("--rays="):
            nrays = int(a.split("=")[1])
    here = os.path.dirname(os.path.abspath(__file__))
    paths = args or sorted(glob.glob(os.path.join(here, "*", "scene.json")))
    bad = 0
    for p in paths:
        errors, stray = check(p, nrays)
        bad += len(errors) + stray
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
