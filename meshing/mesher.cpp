#include "meshing/mesher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>

#include "core/box_tree.h"
#include "core/error.h"
#include "core/polygon2.h"
#include "core/progress.h"
#include "meshing/region_mesher.h"

namespace radsim {

namespace {

// A plane shared by the polygons of one region: n·x = d, and its 2D frame.
struct Region {
    int material;
    Vec3 n, t, b;
    double d;
    std::vector<int> polygons;
    Box3 box;         // of its polygons
    double snap = 0;  // its 2D grid step (mesh_scene)
    double extent() const { return length(box.hi - box.lo); }
};

// The mesher's tolerances follow the size of what they compare, not the
// scene's bounding box: one stray vertex kilometres away (site coordinates
// in an export) must not make the whole building's planes 5 cm thick.
// `scale` is a size of the scene that such outliers do not move (robust_scale);
// a polygon may sit 1e-5 of that, or of the smaller of itself and the region
// it is tested against when both are larger, off the region's plane.
struct Tolerance {
    double scale;
    double dist(double a, double b) const { return 1e-5 * std::max(scale, std::min(a, b)); }
};

double extent_of(const std::vector<Vec3>& V) {
    Box3 b;
    for (const Vec3& v : V) b.extend(v);
    return length(b.hi - b.lo);
}

// Diagonal of the box of the 1st to 99th percentile of the vertices' coordinates
// on each axis: the size of the building without its stray far vertices. When
// that is more than a quarter of the scene's diagonal nothing stands far off,
// and the diagonal is kept (the meshes of ordinary scenes do not move).
double robust_scale(const Scene& scene, double diag) {
    std::vector<double> c[3];
    for (const auto& p : scene.polygons)
        for (const Vec3& v : p.vertices) {
            c[0].push_back(v.x);
            c[1].push_back(v.y);
            c[2].push_back(v.z);
        }
    if (c[0].empty()) return diag;
    Vec3 span;
    double* out[3] = {&span.x, &span.y, &span.z};
    for (int a = 0; a < 3; ++a) {
        std::vector<double>& x = c[a];
        const size_t lo = x.size() / 100, hi = x.size() - 1 - x.size() / 100;
        std::nth_element(x.begin(), x.begin() + long(lo), x.end());
        const double xl = x[lo];
        std::nth_element(x.begin(), x.begin() + long(hi), x.end());
        *out[a] = x[hi] - xl;
    }
    const double s = length(span);
    return s > 0 && s < 0.25 * diag ? s : diag;
}

struct Key {
    int m, x, y, z;
    bool operator==(const Key& o) const { return m == o.m && x == o.x && y == o.y && z == o.z; }
};
struct KeyHash {
    size_t operator()(const Key& k) const {
        return (size_t(k.m) * 73856093u) ^ (size_t(k.x) * 19349663u) ^ (size_t(k.y) * 83492791u) ^
               (size_t(k.z) * 2654435761u);
    }
};

// Groups polygons by material and oriented plane (within angle and distance
// tolerances); buckets of quantised normals keep this near linear.
std::vector<Region> find_regions(const Scene& scene, const Tolerance& tol) {
    const double kCosTol = std::cos(0.25 * M_PI / 180);
    const double kQuant = 64;
    std::vector<Region> regions;
    std::unordered_map<Key, std::vector<int>, KeyHash> buckets;
    for (size_t pi = 0; pi < scene.polygons.size(); ++pi) {
        const InputPolygon& p = scene.polygons[pi];
        Vec3 n = polygon_normal(p.vertices);
        if (length(n) == 0) continue;
        Vec3 c;
        for (auto& v : p.vertices) c += v;
        c = c / double(p.vertices.size());
        const double ext = extent_of(p.vertices);
        int qx = int(std::lround(n.x * kQuant)), qy = int(std::lround(n.y * kQuant)),
            qz = int(std::lround(n.z * kQuant));
        int found = -1;
        for (int dx = -1; dx <= 1 && found < 0; ++dx)
            for (int dy = -1; dy <= 1 && found < 0; ++dy)
                for (int dz = -1; dz <= 1 && found < 0; ++dz) {
                    auto it = buckets.find({p.material, qx + dx, qy + dy, qz + dz});
                    if (it == buckets.end()) continue;
                    for (int ri : it->second) {
                        const Region& r = regions[ri];
                        if (dot(r.n, n) < kCosTol) continue;
                        const double dist_tol = tol.dist(ext, r.extent());
                        bool on = true;
                        for (auto& v : p.vertices)
                            on = on && std::fabs(dot(r.n, v) - r.d) <= dist_tol;
                        if (on) {
                            found = ri;
                            break;
                        }
                    }
                }
        if (found < 0) {
            Region r;
            r.material = p.material;
            r.n = n;
            r.d = dot(n, c);
            orthonormal_basis(n, r.t, r.b);  // right-handed: t x b = n, so CCW stays CCW
            found = int(regions.size());
            regions.push_back(r);
            buckets[{p.material, qx, qy, qz}].push_back(found);
        }
        regions[found].polygons.push_back(int(pi));
        for (const Vec3& v : p.vertices) regions[found].box.extend(v);
    }
    return regions;
}

// Where polygon V (unit normal nv) meets region R's plane so that it can hide
// part of R's front, as 3D segments in R's plane: the edges of V that lie in
// the plane when V stands on R's front side (the foot of a block on a floor,
// of a wall on a slab), the stretches of the line along which V passes
// through the plane (a wall through a slab, a rafter through a roof: the
// faces of a solid that passes through a surface outline the part of it the
// solid buries), or V's edges cast onto the plane when V is parallel to it
// and no further in front than `near`.
void plane_contacts(const std::vector<Vec3>& V, const Vec3& nv, const Region& R, double tol,
                    double near, std::vector<std::array<Vec3, 2>>& out) {
    const size_t n = V.size();
    std::vector<double> s(n);
    double lo = HUGE_VAL, hi = -HUGE_VAL;  // V's extent off R's plane
    for (size_t k = 0; k < n; ++k) {
        s[k] = dot(R.n, V[k]) - R.d;
        lo = std::min(lo, s[k]);
        hi = std::max(hi, s[k]);
    }
    if (std::fabs(dot(nv, R.n)) > 0.99 && lo > tol) {
        // (Nearly) parallel, wholly and close in front (a lamp under a
        // ceiling, a rug on a floor): its outline, cast straight onto R, is
        // where R's light changes abruptly. (Coincident surfaces facing the
        // same way are cut out instead: find_covers.)
        if (hi <= near)
            for (size_t k = 0; k < n; ++k)
                out.push_back({V[k] - R.n * s[k], V[(k + 1) % n] - R.n * s[(k + 1) % n]});
        return;
    }
    lo = std::min(lo, 0.0);
    hi = std::max(hi, 0.0);
    if (hi <= tol) return;  // nothing of V in front of R
    if (lo >= -tol) {       // standing on R's front: its edges in the plane
        for (size_t k = 0; k < n; ++k)
            if (std::fabs(s[k]) <= tol && std::fabs(s[(k + 1) % n]) <= tol)
                out.push_back({V[k], V[(k + 1) % n]});
        return;
    }
    // Passing through: the points where V's boundary meets the plane, ordered
    // along the line of the two planes; V covers the stretches between
    // consecutive points whose middle lies inside V.
    Vec3 line = cross(R.n, nv);
    if (length(line) == 0) return;
    line = normalize(line);
    std::vector<Vec3> pts;
    for (size_t k = 0; k < n; ++k) {
        const double sa = s[k], sb = s[(k + 1) % n];
        if (std::fabs(sa) <= tol)
            pts.push_back(V[k] - R.n * sa);
        else if (std::fabs(sb) > tol && (sa < 0) != (sb < 0))
            pts.push_back(V[k] + (V[(k + 1) % n] - V[k]) * (sa / (sa - sb)));
    }
    std::sort(pts.begin(), pts.end(),
              [&](const Vec3& a, const Vec3& b) { return dot(a, line) < dot(b, line); });
    Vec3 t, b;
    orthonormal_basis(nv, t, b);
    std::vector<Ring2> ring(1);
    for (const Vec3& v : V) ring[0].push_back({dot(v, t), dot(v, b)});
    for (size_t k = 0; k + 1 < pts.size(); ++k) {
        if (dot(pts[k + 1] - pts[k], line) <= tol) continue;
        const Vec3 mid = (pts[k] + pts[k + 1]) * 0.5;
        if (inside_rings(ring, {dot(mid, t), dot(mid, b)})) out.push_back({pts[k], pts[k + 1]});
    }
}

// Where other surfaces stand on, pass through or hang close in front of a
// region (plane_contacts), in the region's 2D frame, snapped: mesh_region
// makes them patch edges.
std::vector<std::vector<std::array<Vec2, 2>>> find_contacts(const Scene& scene,
                                                            const std::vector<Region>& regions,
                                                            const BoxTree& tree,
                                                            const Tolerance& tol, double near) {
    std::vector<std::vector<std::array<Vec2, 2>>> out(regions.size());
    std::vector<std::array<Vec3, 2>> segs;
    std::unordered_map<int, size_t>
        first;  // per region touched by region ri: where ri's segments start
    for (size_t ri = 0; ri < regions.size(); ++ri) {
        check_stop();  // seconds on a large export: a stop must not wait for it
        first.clear();
        for (int pi : regions[ri].polygons) {
            const std::vector<Vec3>& V = scene.polygons[size_t(pi)].vertices;
            Box3 pb;
            for (const Vec3& v : V) pb.extend(v);
            const double ext = length(pb.hi - pb.lo);
            pb = Box3{pb.lo - Vec3(near, near, near), pb.hi + Vec3(near, near, near)};
            tree.any([&](const Box3& box) { return box.overlaps(pb); },
                     [&](int rj) {
                         const Region& R = regions[size_t(rj)];
                         if (size_t(rj) == ri) return false;
                         segs.clear();
                         plane_contacts(V, regions[ri].n, R, tol.dist(ext, R.extent()), near, segs);
                         const Vec3 o = R.n * R.d;
                         const double snap = R.snap;
                         auto flat = [&](const Vec3& p) {
                             return Vec2{std::round(dot(p - o, R.t) / snap) * snap,
                                         std::round(dot(p - o, R.b) / snap) * snap};
                         };
                         if (!segs.empty()) first.emplace(rj, out[size_t(rj)].size());
                         for (const auto& sg : segs)
                             out[size_t(rj)].push_back({flat(sg[0]), flat(sg[1])});
                         return false;  // every region the polygon meets
                     });
        }
        // An edge that two of ri's polygons share, run in opposite directions,
        // is inside ri's surface (a triangulated face's diagonal), not an outline.
        for (const auto& [rj, start] : first) {
            auto& segs2 = out[size_t(rj)];
            auto key = [](const std::array<Vec2, 2>& s) {
                const bool fwd = s[0].x < s[1].x || (s[0].x == s[1].x && s[0].y < s[1].y);
                return std::make_tuple(fwd ? s[0].x : s[1].x, fwd ? s[0].y : s[1].y,
                                       fwd ? s[1].x : s[0].x, fwd ? s[1].y : s[0].y, fwd);
            };
            // Equal keys sort together; within a run, as many forward as backward copies cancel.
            std::vector<std::tuple<double, double, double, double, bool>> keys;
            for (size_t k = start; k < segs2.size(); ++k) keys.push_back(key(segs2[k]));
            std::vector<size_t> order(keys.size());
            for (size_t k = 0; k < order.size(); ++k) order[k] = k;
            std::sort(order.begin(), order.end(),
                      [&](size_t a, size_t b) { return keys[a] < keys[b]; });
            std::vector<uint8_t> drop(keys.size(), 0);
            auto same_edge = [&](size_t a, size_t b) {
                return std::get<0>(keys[a]) == std::get<0>(keys[b]) &&
                       std::get<1>(keys[a]) == std::get<1>(keys[b]) &&
                       std::get<2>(keys[a]) == std::get<2>(keys[b]) &&
                       std::get<3>(keys[a]) == std::get<3>(keys[b]);
            };
            for (size_t k = 0; k < order.size();) {
                size_t e = k;
                while (e < order.size() && same_edge(order[k], order[e])) ++e;
                // [k, e): one edge; sorted by direction, backward copies first.
                size_t back = 0;
                while (k + back < e && !std::get<4>(keys[order[k + back]])) ++back;
                const size_t fwd = e - k - back, pairs = std::min(back, fwd);
                for (size_t m = 0; m < pairs; ++m)
                    drop[order[k + m]] = drop[order[k + back + m]] = 1;
                k = e;
            }
            size_t w = start;
            for (size_t k = start; k < segs2.size(); ++k)
                if (!drop[k - start]) segs2[w++] = segs2[k];
            segs2.resize(w);
        }
    }
    return out;
}

// Bounding box of each region's polygons, grown by the largest plane
// tolerance a polygon may have against it.
std::vector<Box3> region_boxes(const std::vector<Region>& regions, const Tolerance& tol) {
    std::vector<Box3> boxes(regions.size());
    for (size_t ri = 0; ri < regions.size(); ++ri) {
        const Box3& b = regions[ri].box;
        const double pad = tol.dist(regions[ri].extent(), regions[ri].extent());
        if (!b.empty()) boxes[ri] = Box3{b.lo - Vec3(pad, pad, pad), b.hi + Vec3(pad, pad, pad)};
    }
    return boxes;
}

// Where two regions (of different materials: one material's coplanar polygons
// are one region) lie in one plane and face the same way, only one surface
// can be there: the later region in the scene keeps the overlap, as a later
// coat of paint would. Per region, the polygons of the later coincident
// regions, in its 2D frame, snapped: mesh_region cuts them out.
std::vector<std::vector<Ring2>> find_covers(const Scene& scene, const std::vector<Region>& regions,
                                            const std::vector<Box3>& boxes, const BoxTree& tree,
                                            const Tolerance& tol) {
    const double kCosTol = std::cos(0.25 * M_PI / 180);
    std::vector<std::vector<Ring2>> out(regions.size());
    for (size_t ri = 0; ri < regions.size(); ++ri) {
        check_stop();
        const Region& r = regions[ri];
        if (boxes[ri].empty()) continue;
        const Vec3 o = r.n * r.d;
        const double snap = r.snap;
        tree.any([&](const Box3& box) { return box.overlaps(boxes[ri]); },
                 [&](int rj) {
                     const Region& c = regions[size_t(rj)];
                     if (size_t(rj) <= ri || dot(c.n, r.n) < kCosTol) return false;
                     for (int pi : c.polygons) {
                         const std::vector<Vec3>& V = scene.polygons[size_t(pi)].vertices;
                         const double dist_tol = tol.dist(extent_of(V), r.extent());
                         bool on = true;
                         for (const Vec3& v : V)
                             on = on && std::fabs(dot(r.n, v) - r.d) <= dist_tol;
                         if (!on) continue;
                         Ring2 ring;
                         for (const Vec3& v : V)
                             ring.push_back({std::round(dot(v - o, r.t) / snap) * snap,
                                             std::round(dot(v - o, r.b) / snap) * snap});
                         out[ri].push_back(std::move(ring));
                     }
                     return false;  // every coincident region
                 });
    }
    return out;
}

double min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
    auto ang = [](const Vec3& p, const Vec3& q, const Vec3& r) {
        Vec3 u = normalize(q - p), v = normalize(r - p);
        return std::acos(std::clamp(dot(u, v), -1.0, 1.0)) * 180 / M_PI;
    };
    return std::min({ang(a, b, c), ang(b, c, a), ang(c, a, b)});
}

// Longest-edge bisection of triangles whose area exceeds `max_area` (only
// needed where CGAL's refinement gave up). The area is that of the triangle
// in 3D, its corners placed by `lift`: an input vertex gets its exact
// coordinates back, up to a grid step from its snapped 2D point, which on an
// unrefined sliver kilometres long is square metres of area.
template <typename Lift>
void split_oversize(RegionTriangles& rt, double max_area, const Lift& lift) {
    for (size_t k = 0; k < rt.tri.size() / 3; ++k) {
        for (int guard = 0; guard < 64; ++guard) {
            int* t = &rt.tri[3 * k];
            Vec2 p[3] = {rt.points[t[0]], rt.points[t[1]], rt.points[t[2]]};
            const Vec3 a3 = lift(p[0]);
            const double area = 0.5 * length(cross(lift(p[1]) - a3, lift(p[2]) - a3));
            if (area <= max_area) break;
            int e = 0;
            double best = -1;
            for (int i = 0; i < 3; ++i) {
                double l = std::hypot(p[(i + 1) % 3].x - p[i].x, p[(i + 1) % 3].y - p[i].y);
                if (l > best) {
                    best = l;
                    e = i;
                }
            }
            int a = t[e], b = t[(e + 1) % 3], c = t[(e + 2) % 3];
            int m = int(rt.points.size());
            rt.points.push_back(
                {0.5 * (rt.points[a].x + rt.points[b].x), 0.5 * (rt.points[a].y + rt.points[b].y)});
            rt.tri[3 * k] = a;
            rt.tri[3 * k + 1] = m;
            rt.tri[3 * k + 2] = c;
            rt.tri.insert(rt.tri.end(), {m, b, c});
        }
    }
}

// One line for stderr: the region that lost area or on which CGAL failed,
// what was done instead, what was lost.
std::string region_warning(const Scene& scene, const Region& r, const RegionTriangles& rt) {
    std::string what =
        rt.failure.empty() ? "slivers thinner than the simplification tolerance" : rt.failure;
    std::replace(what.begin(), what.end(), '\n', ' ');
    char lost[64] = "no area lost";
    if (rt.dropped_area > 0)
        std::snprintf(lost, sizeof lost, "%.3g m\xc2\xb2 left out", rt.dropped_area);
    const std::string& material = scene.materials[size_t(r.material)].name;
    const std::string& origin = scene.polygons[size_t(r.polygons[0])].origin;
    std::vector<char> line(material.size() + origin.size() + what.size() + 160);
    std::snprintf(line.data(), line.size(),
                  "radsim: warning: meshing the region of material '%s' at %s (%zu polygons): "
                  "%s; %s\n",
                  material.c_str(), origin.c_str(), r.polygons.size(), what.c_str(), lost);
    return line.data();
}

}  // namespace

PatchMesh mesh_scene(const Scene& scene, const MeshingOptions& opt, MeshingStats* stats_out) {
    progress_begin("meshing", 0, "regions");  // regions not yet found: the stage name only
    MeshingStats st;
    st.input_polygons = scene.polygons.size();
    Vec3 lo(HUGE_VAL, HUGE_VAL, HUGE_VAL), hi = -lo;
    for (const auto& p : scene.polygons) {
        st.input_area += polygon_area(p.vertices);
        for (auto& v : p.vertices) {
            lo = vmin(lo, v);
            hi = vmax(hi, v);
        }
    }
    const double diag = std::max(length(hi - lo), 1e-9);
    const Tolerance tol{robust_scale(scene, diag)};
    const double max_edge =
        std::sqrt(4 * opt.max_patch_area / std::sqrt(3.0));  // equilateral of the target area

    std::vector<Region> regions = find_regions(scene, tol);
    // Each region's 2D grid, which merges near-duplicate vertices: a power of
    // two near 1e-7 of its size (of the scene's, for any smaller region), so
    // that coordinates such as 0.5 or 3 stay exact.
    for (Region& r : regions)
        r.snap = std::exp2(std::floor(std::log2(1e-7 * std::max(tol.scale, r.extent()))));
    const std::vector<Box3> boxes = region_boxes(regions, tol);
    const BoxTree tree(boxes);
    // Parallel surfaces closer in front of a region than a tenth of a patch edge
    // outline its patches (their shadow edge is sharp at the scale of a patch;
    // FZK-Haus: 7% more patches at a tenth, 23% at a quarter).
    const auto contacts = find_contacts(scene, regions, tree, tol, 0.1 * max_edge);
    const auto covers = find_covers(scene, regions, boxes, tree, tol);
    PatchMesh m;
    m.region_rings.resize(regions.size());
    const bool glazed = std::any_of(scene.materials.begin(), scene.materials.end(),
                                    [](const Material& mat) { return mat.transmits(); });
    const bool diffusing = scene.diffusing();
    progress_begin("meshing", regions.size(), "regions");
    for (size_t ri = 0; ri < regions.size(); ++ri) {
        check_stop();
        if (ri > 0) progress_add();  // region ri - 1 is done
        const Region& r = regions[ri];
        const Vec3 origin = r.n * r.d;
        const double snap = r.snap;
        // Patches are refined to a little under max_patch_area: giving the input
        // vertices back their exact coordinates (below) moves each by up to a
        // grid step, which changes a triangle's area by at most perimeter x step.
        const double area_target =
            opt.max_patch_area - std::min(0.01 * opt.max_patch_area, 3 * max_edge * snap);
        std::vector<Ring2> rings;
        // Input vertices by their snapped 2D point: a patch vertex that is one
        // of them gets its exact 3D coordinates back, so that regions meeting
        // at an edge share its ends bit for bit (through their 2D frames and
        // the snap they differ by up to a grid step: cracks that rays leak through).
        std::map<std::pair<double, double>, Vec3> input_vertex;
        for (int pi : r.polygons) {
            Ring2 ring;
            for (const Vec3& v : scene.polygons[pi].vertices) {
                Vec3 q = v - origin;
                ring.push_back(
                    {std::round(dot(q, r.t) / snap) * snap, std::round(dot(q, r.b) / snap) * snap});
                input_vertex.emplace(std::make_pair(ring.back().x, ring.back().y), v);
            }
            rings.push_back(std::move(ring));
        }
        auto lift = [&](const Vec2& p) {
            auto it = input_vertex.find({p.x, p.y});
            return it != input_vertex.end() ? it->second : origin + r.t * p.x + r.b * p.y;
        };
        // Boundary detail far below the patch size (collinear remnants of slivers, export noise) is
        // dropped.
        RegionTriangles rt =
            mesh_region(rings, area_target, opt.min_angle_bound,
                        std::max(10 * snap, 1e-4 * max_edge), contacts[ri], covers[ri]);
        st.dropped_area += rt.dropped_area;
        st.recovered_regions += !rt.failure.empty();
        if (opt.warn && (!rt.failure.empty() || rt.dropped_area > 0)) {
            const std::string line = region_warning(scene, r, rt);
            std::fputs(line.c_str(), stderr);
            if (opt.warnings) opt.warnings->push_back(line);
        }
        if (!rt.angle_bounded) st.size_only_regions++;
        st.covered_area += rt.covered_area;
        if (rt.tri.empty()) {
            st.dropped_polygons += r.polygons.size();
            continue;
        }
        if (!rt.refined) {
            st.fallback_regions++;
            split_oversize(rt, area_target, lift);
        }
        st.region_area += rt.union_area;
        st.regions++;
        st.contact_edges += rt.contact_edges;
        // The rings' input vertices with their exact coordinates, as the
        // patches': the rings of regions meeting at an edge share its ends
        // (solvers/geometry/closed_rooms.h matches them).
        for (const Ring2& ring : rt.boundary) {
            m.region_rings[ri].emplace_back();
            for (const Vec2& p : ring) m.region_rings[ri].back().push_back(lift(p));
        }
        const Material& mat = scene.materials[r.material];
        for (int side = 0; side < (mat.two_sided ? 2 : 1); ++side) {
            uint32_t base = uint32_t(m.positions.size());
            for (const Vec2& p : rt.points) m.positions.push_back(lift(p));
            size_t first_patch = m.area.size();
            for (size_t k = 0; k < rt.tri.size() / 3; ++k) {
                uint32_t a = base + rt.tri[3 * k], b = base + rt.tri[3 * k + 1],
                         c = base + rt.tri[3 * k + 2];
                if (side == 1) std::swap(b, c);
                Vec3 pa = m.positions[a], pb = m.positions[b], pc = m.positions[c];
                double area = 0.5 * length(cross(pb - pa, pc - pa));
                if (!(area > 0)) continue;
                m.tri.insert(m.tri.end(), {a, b, c});
                m.centroid.push_back((pa + pb + pc) / 3.0);
                m.normal.push_back(side == 0 ? r.n : -r.n);
                m.area.push_back(area);
                m.reflectance.push_back(mat.reflectance);
                m.exitance.push_back(mat.exitance);
                if (glazed) m.transmittance.push_back(mat.transmittance);
                if (diffusing) m.diffuse_transmittance.push_back(mat.diffuse_transmittance);
                m.material.push_back(r.material);
                m.region.push_back(int(ri));
                m.is_twin.push_back(uint8_t(side));
                m.twin.push_back(-1);
                if (side == 0) {
                    m.geom_patch.push_back(uint32_t(m.area.size() - 1));
                    st.mesh_area += area;
                    double ang = min_angle_deg(pa, pb, pc);
                    st.min_angle_deg = std::min(st.min_angle_deg, ang);
                    if (ang >= 20) st.well_shaped_area += area;
                    double lmax = std::max({length(pb - pa), length(pc - pb), length(pa - pc)});
                    st.max_aspect =
                        std::max(st.max_aspect, lmax * lmax * std::sqrt(3.0) / (4 * area));
                }
            }
            if (side == 1) {  // link front and back patches of the same triangle
                size_t nfront = m.area.size() - first_patch;
                for (size_t k = 0; k < nfront; ++k) {
                    m.twin[first_patch - nfront + k] = int(first_patch + k);
                    m.twin[first_patch + k] = int(first_patch - nfront + k);
                }
            }
        }
    }
    if (!regions.empty()) progress_add();
    m.build_vertex_adjacency();
    st.patches = m.size();
    st.vertices = m.positions.size();
    if (stats_out) *stats_out = st;
    return m;
}

}  // namespace radsim
