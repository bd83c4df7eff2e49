#include "solvers/radiosity/near_pairs.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "core/sampling.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/geometry/visibility.h"
#include "solvers/radiosity/form_factor_stages.h"

namespace radsim {

namespace {

Box3 patch_box(const PatchMesh& m, int p) {
    Box3 b;
    for (int k = 0; k < 3; ++k) b.extend(m.vertex(uint32_t(p), k));
    return b;
}

bool overlap(const Box3& a, const Box3& b) {
    return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y &&
           a.lo.z <= b.hi.z && b.lo.z <= a.hi.z;
}

// Closed-form factor from the centroid of the smaller patch of (a, b) to the larger.
double centroid_factor(const PatchMesh& m, int a, int b, double eps) {
    int s = m.area[size_t(a)] <= m.area[size_t(b)] ? a : b, o = s == a ? b : a;
    const Vec3 tri[3] = {m.vertex(uint32_t(o), 0), m.vertex(uint32_t(o), 1),
                         m.vertex(uint32_t(o), 2)};
    return point_to_polygon_factor(m.centroid[size_t(s)] + m.normal[size_t(s)] * eps,
                                   m.normal[size_t(s)], tri, 3);
}

// Some vertex of patch b lies strictly in front of patch a's plane.
bool in_front(const PatchMesh& m, int a, int b, double eps) {
    for (int k = 0; k < 3; ++k)
        if (dot(m.vertex(uint32_t(b), k) - m.centroid[a], m.normal[a]) > eps) return true;
    return false;
}

}  // namespace

std::vector<std::vector<int>> find_near_pairs(const SceneGeometry& geo, double reach,
                                              double min_factor) {
    const PatchMesh& m = geo.mesh();
    const size_t n = m.size();
    std::vector<std::vector<int>> near(n);
    const double eps = geo.epsilon();
    std::vector<int> found;
    for (size_t i = 0; i < n; ++i) {
        double r = 0;
        for (int k = 0; k < 3; ++k)
            r = std::max(r, length(m.vertex(uint32_t(i), k) - m.centroid[i]));
        Box3 q = patch_box(m, int(i));
        q.lo -= Vec3(1, 1, 1) * (reach * r);
        q.hi += Vec3(1, 1, 1) * (reach * r);
        found.clear();
        geo.triangles().any([&](const Box3& b) { return overlap(q, b); },
                            [&](int prim) {
                                int p = int(m.geom_patch[size_t(prim)]);
                                for (int c : {p, m.twin[size_t(p)]})
                                    if (c >= 0 && m.region[size_t(c)] != m.region[i])
                                        found.push_back(c);
                                return false;
                            });
        for (int j : found) {
            if (!overlap(q, patch_box(m, j))) continue;
            if (!in_front(m, int(i), j, eps) || !in_front(m, j, int(i), eps)) continue;
            if (centroid_factor(m, int(i), j, eps) < min_factor) continue;
            near[i].push_back(j);
            near[size_t(j)].push_back(int(i));
        }
    }
    for (auto& v : near) {
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end()), v.end());
    }
    return near;
}

double near_pair_factor(const SceneGeometry& geo, int i, int j, int points, int vis_rays,
                        uint64_t seed, size_t* rays) {
    const PatchMesh& m = geo.mesh();
    // Quadrature over the smaller patch, the other one exact.
    int s = m.area[size_t(i)] <= m.area[size_t(j)] ? i : j, o = s == i ? j : i;
    const Vec3 tri[3] = {m.vertex(uint32_t(o), 0), m.vertex(uint32_t(o), 1),
                         m.vertex(uint32_t(o), 2)};
    const Vec3 n = m.normal[size_t(s)];
    const uint64_t key = stream_key(seed, Stream::NearPair, uint64_t(s), uint64_t(o));
    const Scramble2 scramble = scrambles(key);
    constexpr int kMaxPoints = 64;
    points = std::clamp(points, 1, kMaxPoints);
    std::array<Vec3, kMaxPoints> pts;
    std::array<double, kMaxPoints> f;
    Box3 box;
    for (int k = 0; k < points; ++k) {
        double u1, u2;
        sample_02(uint32_t(k), scramble, u1, u2);
        pts[size_t(k)] = geo.offset(geo.sample_point(s, u1, u2), s);
        f[size_t(k)] = point_to_polygon_factor(pts[size_t(k)], n, tri, 3);
        box.extend(pts[size_t(k)]);
    }
    Box3 target;
    for (const Vec3& v : tri) target.extend(v);
    const bool clear = geo.shaft_clear(box, target, m.region[size_t(s)], m.region[size_t(o)]);
    double sum = 0;
    for (int k = 0; k < points; ++k) {
        double v = f[size_t(k)];
        if (v <= 0) continue;
        if (!clear) {
            v *=
                visible_fraction(geo, pts[size_t(k)], n, o, vis_rays, derive_key(key, uint64_t(k)));
            if (rays) *rays += size_t(vis_rays);
        }
        sum += v;
    }
    return m.area[size_t(s)] * sum / points;
}

namespace ff_detail {

void near_pair_entries(const SceneGeometry& geo, const FormFactorOptions& opt,
                       const RowKinds& kinds, const std::vector<uint8_t>& computed,
                       std::vector<std::vector<Entry>>& entries, FormFactorStats& ff,
                       std::atomic<size_t>& rays) {
    if (kinds.near.empty()) return;
    const size_t n = geo.mesh().size();
    std::vector<std::pair<int, int>> pairs;
    auto takes_part = [&](size_t i) { return computed[i] || kinds.skip[i]; };
    for (size_t i = 0; i < n; ++i)
        for (int j : kinds.near[i])
            if (size_t(j) > i && takes_part(i) && takes_part(size_t(j)))
                pairs.push_back({int(i), j});
    std::vector<double> value(pairs.size());
    progress_begin("near pairs", pairs.size(), "pairs");
    tbb::parallel_for(tbb::blocked_range<size_t>(0, pairs.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                          size_t local = 0;
                          for (size_t k = r.begin(); k != r.end(); ++k) {
                              if (stop_signal()) return;
                              // One shadow ray per point where the shaft is not clear: the points
                              // are stratified.
                              value[k] = near_pair_factor(geo, pairs[k].first, pairs[k].second,
                                                          opt.near_points, 1, opt.seed, &local);
                              progress_add();
                          }
                          rays += local;
                      });
    check_stop();
    for (size_t k = 0; k < pairs.size(); ++k)
        if (value[k] > 0) entries[size_t(pairs[k].first)].push_back({pairs[k].second, value[k]});
    ff.near_pairs = pairs.size();
}

}  // namespace ff_detail

}  // namespace radsim
