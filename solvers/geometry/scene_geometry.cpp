#include "solvers/geometry/scene_geometry.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/glazing.h"
#include "core/sampling.h"
#include "solvers/geometry/shaft.h"

namespace radsim {

SceneGeometry::SceneGeometry(const PatchMesh& mesh, bool brute_force) : mesh_(mesh) {
    std::vector<Vec3> soup;
    soup.reserve(mesh.geom_patch.size() * 3);
    Vec3 lo(HUGE_VAL, HUGE_VAL, HUGE_VAL), hi = -lo;
    for (uint32_t p : mesh.geom_patch)
        for (int k = 0; k < 3; ++k) {
            Vec3 v = mesh.vertex(p, k);
            soup.push_back(v);
            lo = vmin(lo, v);
            hi = vmax(hi, v);
        }
    diag_ = soup.empty() ? 1.0 : std::max(length(hi - lo), 1e-12);
    // Float precision of Embree's hit points is about 1e-7 of the scene size.
    eps_ = 2e-6 * diag_;
    tracer_ = brute_force ? make_brute_force_tracer(soup) : make_embree_tracer(soup);
    std::vector<Box3> boxes(mesh.geom_patch.size());
    for (size_t k = 0; k < boxes.size(); ++k)
        for (int c = 0; c < 3; ++c) boxes[k].extend(soup[3 * k + size_t(c)]);
    triangles_ = BoxTree(boxes);

    // Convex enclosure test: every vertex lies on or in front of every patch
    // plane (tested once per distinct plane, i.e. per region).
    convex_ = !soup.empty();
    std::map<int, int> region_patch;
    for (uint32_t p : mesh.geom_patch) region_patch.emplace(mesh.region[p], int(p));
    for (auto& [r, p] : region_patch) {
        if (!convex_) break;
        if (mesh.twin[p] >= 0) {
            convex_ = false;
            break;
        }  // a two-sided sheet inside a room occludes
        const Vec3 n = mesh.normal[p], c = mesh.centroid[p];
        for (const Vec3& v : soup)
            if (dot(v - c, n) < -eps_) {
                convex_ = false;
                break;
            }
        planes_.push_back({n, dot(n, c)});
    }
    if (!convex_) planes_.clear();
    // A pane of clear glass is no certain occluder: it gets none.
    std::vector<uint8_t> clear_region(mesh.region_rings.size(), 0);
    for (size_t p = 0; p < mesh.size() && mesh.glazed(); ++p)
        if (mesh.clear(p) && size_t(mesh.region[p]) < clear_region.size())
            clear_region[size_t(mesh.region[p])] = 1;
    occluders_.reserve(mesh.region_rings.size());
    for (size_t r = 0; r < mesh.region_rings.size(); ++r)
        occluders_.emplace_back(clear_region[r] ? std::vector<std::vector<Vec3>>{}
                                                : mesh.region_rings[r]);
    if (!convex_) rooms_ = ClosedRooms(mesh, eps_);
}

bool SceneGeometry::sees_all_unoccluded(const Vec3& p) const {
    if (!convex_) return false;
    for (auto& [n, d] : planes_)
        if (dot(n, p) < d - eps_) return false;
    return true;
}

bool SceneGeometry::shaft_clear(const Box3& a, const Box3& b, int skip_a, int skip_b) const {
    const Shaft shaft(a, b);
    return !triangles_.any([&](const Box3& box) { return shaft.may_overlap(box, eps_); },
                           [&](int k) {
                               uint32_t p = mesh_.geom_patch[size_t(k)];
                               int r = mesh_.region[p];
                               if (r == skip_a || r == skip_b) return false;
                               const uint32_t* t = &mesh_.tri[3 * size_t(p)];
                               return shaft.may_enter(mesh_.positions[t[0]], mesh_.positions[t[1]],
                                                      mesh_.positions[t[2]], eps_);
                           });
}

bool SceneGeometry::blocks_shaft(int region, const Box3& a, const Box3& b) const {
    if (region < 0 || size_t(region) >= occluders_.size()) return false;
    return occluders_[size_t(region)].blocks(a, b, eps_);
}

bool SceneGeometry::certainly_blocked(const Vec3& from, const Vec3& to, const Box3& a,
                                      const Box3& b, int target_region, int skip_region,
                                      uint64_t* rays) const {
    if (mesh_.region_rings.empty()) return false;
    const Vec3 d = to - from;
    const double len = length(d);
    if (!(len > 2 * eps_)) return false;
    Ray ray{from, d, 0, 1 - eps_ / len};
    // The first surfaces along the way (a wall's near face may have a door
    // where its far face, or the next wall, has none).
    for (int surface = 0; surface < kBlockerTries; ++surface) {
        const Hit h = tracer_->intersect(ray);
        if (rays) ++*rays;
        if (!h.hit()) return false;
        const int r = mesh_.region[mesh_.geom_patch[size_t(h.prim)]];
        if (r == target_region) return false;
        if (r != skip_region && blocks_shaft(r, a, b)) return true;
        ray.tnear = h.t + eps_ / len;
        if (!(ray.tnear < ray.tfar)) return false;
    }
    return false;
}

int SceneGeometry::classify(const Ray& r, const Hit& h) const {
    if (!h.hit()) return kMiss;
    uint32_t p = mesh_.geom_patch[h.prim];
    bool front = dot(r.dir, mesh_.normal[p]) < 0;
    int id = mesh_.hit_patch(uint32_t(h.prim), front);
    return id >= 0 ? id : kBack;
}

int SceneGeometry::trace(const Ray& r, Hit* hit) const {
    Hit h = tracer_->intersect(r);
    if (hit) *hit = h;
    return classify(r, h);
}

Vec3 SceneGeometry::sensor_origin(const Vec3& p, const Vec3& n) const {
    // Look back at p from epsilon() in front of it: a surface there that faces
    // the sensor's way is the one the sensor lies on. (An emitter a micrometre
    // in front faces the other way, and the sensor keeps its place.)
    Ray back{p + n * eps_, -n, 0, 2 * eps_};
    Hit h = tracer_->intersect(back);
    if (h.hit() && dot(n, mesh_.normal[mesh_.geom_patch[h.prim]]) > 0) return p + n * eps_;
    return p;
}

Rgb SceneGeometry::transmission(int patch, const Vec3& d) const {
    const double c = dot(d, mesh_.normal[size_t(patch)]) / length(d);
    return clear_glass_transmittance(mesh_.transmittance[size_t(patch)], c);
}

Rgb SceneGeometry::segment_transmittance(const Ray& r, bool* crossed) const {
    if (crossed) *crossed = false;
    if (!tracer_->occluded(r)) return Rgb(1.0);
    if (!glazed()) return Rgb(0.0);
    Rgb w(1.0);
    bool any = false;
    const int id = trace_glazed(r, nullptr, w, [&](int, const Hit&, const Rgb&) { any = true; });
    if (crossed) *crossed = any && id == kMiss;
    return id == kMiss ? w : Rgb(0.0);
}

Vec3 SceneGeometry::sample_point(int patch, double u1, double u2) const {
    return triangle_point(mesh_.vertex(patch, 0), mesh_.vertex(patch, 1), mesh_.vertex(patch, 2),
                          u1, u2);
}

}  // namespace radsim
