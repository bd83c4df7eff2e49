#include "meshing/mesher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "core/box_tree.h"
#include "core/error.h"
#include "meshing/region_mesher.h"

namespace radsim {

namespace {

// A plane shared by the polygons of one region: n·x = d, and its 2D frame.
struct Region {
    int material;
    Vec3 n, t, b;
    double d;
    std::vector<int> polygons;
};

struct Key {
    int m, x, y, z;
    bool operator==(const Key& o) const { return m == o.m && x == o.x && y == o.y && z == o.z; }
};
struct KeyHash {
    size_t operator()(const Key& k) const {
        return (size_t(k.m) * 73856093u) ^ (size_t(k.x) * 19349663u) ^ (size_t(k.y) * 83492791u) ^ (size_t(k.z) * 2654435761u);
    }
};

// Groups polygons by material and oriented plane (within angle and distance
// tolerances); buckets of quantised normals keep this near linear.
std::vector<Region> find_regions(const Scene& scene, double dist_tol) {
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
        int qx = int(std::lround(n.x * kQuant)), qy = int(std::lround(n.y * kQuant)), qz = int(std::lround(n.z * kQuant));
        int found = -1;
        for (int dx = -1; dx <= 1 && found < 0; ++dx)
            for (int dy = -1; dy <= 1 && found < 0; ++dy)
                for (int dz = -1; dz <= 1 && found < 0; ++dz) {
                    auto it = buckets.find({p.material, qx + dx, qy + dy, qz + dz});
                    if (it == buckets.end()) continue;
                    for (int ri : it->second) {
                        const Region& r = regions[ri];
                        if (dot(r.n, n) < kCosTol) continue;
                        bool on = true;
                        for (auto& v : p.vertices) on = on && std::fabs(dot(r.n, v) - r.d) <= dist_tol;
                        if (on) { found = ri; break; }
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
    }
    return regions;
}

// Where other surfaces touch a region: edges of polygons of other regions that
// lie in its plane, of polygons standing on its front side (the foot of a
// block on a floor, of a wall on a slab), in the region's 2D frame, snapped.
std::vector<std::vector<std::array<Vec2, 2>>> find_contacts(const Scene& scene, const std::vector<Region>& regions,
                                                            const BoxTree& tree, double dist_tol, double snap) {
    std::vector<std::vector<std::array<Vec2, 2>>> out(regions.size());
    for (size_t ri = 0; ri < regions.size(); ++ri)
        for (int pi : regions[ri].polygons) {
            const std::vector<Vec3>& V = scene.polygons[size_t(pi)].vertices;
            for (size_t k = 0; k < V.size(); ++k) {
                const Vec3 &a = V[k], &b = V[(k + 1) % V.size()];
                Box3 eb;
                eb.extend(a);
                eb.extend(b);
                tree.any([&](const Box3& box) { return box.overlaps(eb); },
                         [&](int rj) {
                             const Region& R = regions[size_t(rj)];
                             if (size_t(rj) == ri || std::fabs(dot(R.n, regions[ri].n)) > 0.99) return false;
                             if (std::fabs(dot(R.n, a) - R.d) > dist_tol || std::fabs(dot(R.n, b) - R.d) > dist_tol)
                                 return false;
                             double lo = 0, hi = 0;  // the polygon's extent off R's plane
                             for (const Vec3& v : V) {
                                 lo = std::min(lo, dot(R.n, v) - R.d);
                                 hi = std::max(hi, dot(R.n, v) - R.d);
                             }
                             if (lo < -dist_tol || hi <= dist_tol) return false;  // not standing on its front
                             const Vec3 o = R.n * R.d;
                             auto flat = [&](const Vec3& p) {
                                 return Vec2{std::round(dot(p - o, R.t) / snap) * snap,
                                             std::round(dot(p - o, R.b) / snap) * snap};
                             };
                             out[size_t(rj)].push_back({flat(a), flat(b)});
                             return false;  // all regions the edge touches
                         });
            }
        }
    return out;
}

// Bounding box of each region's polygons, grown by `pad`.
std::vector<Box3> region_boxes(const Scene& scene, const std::vector<Region>& regions, double pad) {
    std::vector<Box3> boxes(regions.size());
    for (size_t ri = 0; ri < regions.size(); ++ri) {
        for (int pi : regions[ri].polygons)
            for (const Vec3& v : scene.polygons[size_t(pi)].vertices) boxes[ri].extend(v);
        if (!boxes[ri].empty()) boxes[ri] = Box3{boxes[ri].lo - Vec3(pad, pad, pad), boxes[ri].hi + Vec3(pad, pad, pad)};
    }
    return boxes;
}

// Where two regions (of different materials: one material's coplanar polygons
// are one region) lie in one plane and face the same way, only one surface
// can be there: the later region in the scene keeps the overlap, as a later
// coat of paint would. Per region, the polygons of the later coincident
// regions, in its 2D frame, snapped: mesh_region cuts them out.
std::vector<std::vector<Ring2>> find_covers(const Scene& scene, const std::vector<Region>& regions,
                                            const std::vector<Box3>& boxes, const BoxTree& tree, double dist_tol,
                                            double snap) {
    const double kCosTol = std::cos(0.25 * M_PI / 180);
    std::vector<std::vector<Ring2>> out(regions.size());
    for (size_t ri = 0; ri < regions.size(); ++ri) {
        const Region& r = regions[ri];
        if (boxes[ri].empty()) continue;
        const Vec3 o = r.n * r.d;
        tree.any([&](const Box3& box) { return box.overlaps(boxes[ri]); },
                 [&](int rj) {
                     const Region& c = regions[size_t(rj)];
                     if (size_t(rj) <= ri || dot(c.n, r.n) < kCosTol) return false;
                     for (int pi : c.polygons) {
                         const std::vector<Vec3>& V = scene.polygons[size_t(pi)].vertices;
                         bool on = true;
                         for (const Vec3& v : V) on = on && std::fabs(dot(r.n, v) - r.d) <= dist_tol;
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
// needed where CGAL's refinement gave up).
void split_oversize(RegionTriangles& rt, double max_area) {
    for (size_t k = 0; k < rt.tri.size() / 3; ++k) {
        for (int guard = 0; guard < 64; ++guard) {
            int* t = &rt.tri[3 * k];
            Vec2 p[3] = {rt.points[t[0]], rt.points[t[1]], rt.points[t[2]]};
            double area = 0.5 * std::fabs((p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y));
            if (area <= max_area) break;
            int e = 0;
            double best = -1;
            for (int i = 0; i < 3; ++i) {
                double l = std::hypot(p[(i + 1) % 3].x - p[i].x, p[(i + 1) % 3].y - p[i].y);
                if (l > best) { best = l; e = i; }
            }
            int a = t[e], b = t[(e + 1) % 3], c = t[(e + 2) % 3];
            int m = int(rt.points.size());
            rt.points.push_back({0.5 * (rt.points[a].x + rt.points[b].x), 0.5 * (rt.points[a].y + rt.points[b].y)});
            rt.tri[3 * k] = a; rt.tri[3 * k + 1] = m; rt.tri[3 * k + 2] = c;
            rt.tri.insert(rt.tri.end(), {m, b, c});
        }
    }
}

}  // namespace

PatchMesh mesh_scene(const Scene& scene, const MeshingOptions& opt, MeshingStats* stats_out) {
    MeshingStats st;
    st.input_polygons = scene.polygons.size();
    Vec3 lo(HUGE_VAL, HUGE_VAL, HUGE_VAL), hi = -lo;
    for (const auto& p : scene.polygons) {
        st.input_area += polygon_area(p.vertices);
        for (auto& v : p.vertices) { lo = vmin(lo, v); hi = vmax(hi, v); }
    }
    double diag = std::max(length(hi - lo), 1e-9);
    const double dist_tol = 1e-5 * diag;  // how far a polygon may sit off its region's plane
    // 2D grid that merges near-duplicate vertices: a power of two near 1e-7 of the
    // scene, so that coordinates such as 0.5 or 3 stay exact.
    const double snap = std::exp2(std::floor(std::log2(1e-7 * diag)));
    const double max_edge = std::sqrt(4 * opt.max_patch_area / std::sqrt(3.0));  // equilateral of the target area

    std::vector<Region> regions = find_regions(scene, dist_tol);
    const std::vector<Box3> boxes = region_boxes(scene, regions, dist_tol);
    const BoxTree tree(boxes);
    const auto contacts = find_contacts(scene, regions, tree, dist_tol, snap);
    const auto covers = find_covers(scene, regions, boxes, tree, dist_tol, snap);
    PatchMesh m;
    m.region_rings.resize(regions.size());
    for (size_t ri = 0; ri < regions.size(); ++ri) {
        check_stop();
        const Region& r = regions[ri];
        const Vec3 origin = r.n * r.d;
        std::vector<Ring2> rings;
        for (int pi : r.polygons) {
            Ring2 ring;
            for (const Vec3& v : scene.polygons[pi].vertices) {
                Vec3 q = v - origin;
                ring.push_back({std::round(dot(q, r.t) / snap) * snap, std::round(dot(q, r.b) / snap) * snap});
            }
            rings.push_back(std::move(ring));
        }
        // Boundary detail far below the patch size (collinear remnants of slivers, export noise) is dropped.
        RegionTriangles rt;
        try {
            rt = mesh_region(rings, opt.max_patch_area, opt.min_angle_bound, std::max(10 * snap, 1e-4 * max_edge),
                             contacts[ri], covers[ri]);
        } catch (const std::exception&) {
            // CGAL could not take this region at all: fan-triangulate its polygons as they are.
            rt = RegionTriangles{};
            rt.refined = false;
            for (const Ring2& ring : rings)
                for (size_t k = 1; k + 1 < ring.size(); ++k) {
                    int base = int(rt.points.size());
                    rt.points.insert(rt.points.end(), {ring[0], ring[k], ring[k + 1]});
                    double a = 0.5 * ((ring[k].x - ring[0].x) * (ring[k + 1].y - ring[0].y) -
                                      (ring[k + 1].x - ring[0].x) * (ring[k].y - ring[0].y));
                    if (a > 0) rt.tri.insert(rt.tri.end(), {base, base + 1, base + 2});
                    else if (a < 0) rt.tri.insert(rt.tri.end(), {base, base + 2, base + 1});
                    rt.union_area += std::fabs(a);
                }
        }
        if (!rt.angle_bounded) st.size_only_regions++;
        st.covered_area += rt.covered_area;
        if (rt.tri.empty()) {
            st.dropped_polygons += r.polygons.size();
            continue;
        }
        if (!rt.refined) {
            st.fallback_regions++;
            split_oversize(rt, opt.max_patch_area);
        }
        st.region_area += rt.union_area;
        st.regions++;
        st.contact_edges += rt.contact_edges;
        for (const Ring2& ring : rt.boundary) {
            m.region_rings[ri].emplace_back();
            for (const Vec2& p : ring) m.region_rings[ri].back().push_back(origin + r.t * p.x + r.b * p.y);
        }
        const Material& mat = scene.materials[r.material];
        for (int side = 0; side < (mat.two_sided ? 2 : 1); ++side) {
            uint32_t base = uint32_t(m.positions.size());
            for (const Vec2& p : rt.points) m.positions.push_back(origin + r.t * p.x + r.b * p.y);
            size_t first_patch = m.area.size();
            for (size_t k = 0; k < rt.tri.size() / 3; ++k) {
                uint32_t a = base + rt.tri[3 * k], b = base + rt.tri[3 * k + 1], c = base + rt.tri[3 * k + 2];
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
                    st.max_aspect = std::max(st.max_aspect, lmax * lmax * std::sqrt(3.0) / (4 * area));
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
    m.build_vertex_adjacency();
    st.patches = m.size();
    st.vertices = m.positions.size();
    if (stats_out) *stats_out = st;
    return m;
}

}  // namespace radsim
