#include "solvers/lights/direct_light.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/photometry.h"
#include "core/sampling.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/geometry/visibility.h"

namespace radsim {

DirectLight::DirectLight(const SceneGeometry& geo, bool use_convexity, bool use_shafts)
    : geo_(geo), use_convexity_(use_convexity), use_shafts_(use_shafts) {
    const PatchMesh& m = geo.mesh();
    // Groups are the connected pieces of emitting surface (patches that share
    // vertices): one per luminaire, even when several lie in one plane.
    std::vector<int> parent(m.positions.size());
    for (size_t v = 0; v < parent.size(); ++v) parent[v] = int(v);
    auto find = [&](int v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (size_t i = 0; i < m.size(); ++i) {
        if (m.exitance[i].is_zero()) continue;
        int a = find(int(m.tri[3 * i])), b = find(int(m.tri[3 * i + 1])),
            c = find(int(m.tri[3 * i + 2]));
        parent[b] = a;
        parent[find(c)] = a;
    }
    std::map<int, int> index;  // component root -> group
    for (size_t i = 0; i < m.size(); ++i) {
        if (m.exitance[i].is_zero()) continue;
        int root = find(int(m.tri[3 * i]));
        auto it = index.find(root);
        if (it == index.end()) {
            it = index.emplace(root, int(groups_.size())).first;
            groups_.emplace_back();
            groups_.back().region = m.region[i];
        }
        groups_[it->second].patches.push_back(int(i));
        ++count_;
    }
    for (Group& g : groups_) {
        double a = 0;
        Vec3 c;
        for (int e : g.patches) {
            a += m.area[e];
            g.cdf.push_back(a);
            c += m.centroid[e] * m.area[e];
            double r = 0;
            for (int k = 0; k < 3; ++k)
                r = std::max(r, length(m.vertex(uint32_t(e), k) - m.centroid[e]));
            g.patch_radius.push_back(r);
        }
        g.centre = c / a;
        for (double& x : g.cdf) x /= a;
        for (int e : g.patches)
            for (int k = 0; k < 3; ++k) {
                g.radius = std::max(g.radius, length(m.vertex(uint32_t(e), k) - g.centre));
                g.box.extend(m.vertex(uint32_t(e), k));
            }
        g.room = geo.rooms().room_of(size_t(g.patches[0]));
        for (int e : g.patches)
            if (geo.rooms().room_of(size_t(e)) != g.room) g.room = -1;
    }
}

bool DirectLight::shaft_clear(const Box3& points, const Group& g, int skip_region) const {
    if (!use_shafts_) return false;
    bool clear = geo_.shaft_clear(points, g.box, skip_region, g.region);
    shafts_tested_.fetch_add(1, std::memory_order_relaxed);
    if (clear) shafts_clear_.fetch_add(1, std::memory_order_relaxed);
    return clear;
}

bool DirectLight::certainly_blocked(const Box3& points, const Vec3& from, const Group& g,
                                    int skip_region, size_t* rays) const {
    return certainly_blocked(points, from, g.centre, g.box, g.region, skip_region, rays);
}

bool DirectLight::certainly_blocked(const Box3& points, const Vec3& from, const Vec3& centre,
                                    const Box3& target, int region, int skip_region,
                                    size_t* rays) const {
    if (!use_shafts_) return false;
    uint64_t cast = 0;
    const bool blocked =
        geo_.certainly_blocked(from, centre, points, target, region, skip_region, &cast);
    if (rays) *rays += cast;
    if (blocked) shafts_blocked_.fetch_add(1, std::memory_order_relaxed);
    return blocked;
}

double DirectLight::group_visibility(const Group& g, const Vec3& p, const Vec3& n, uint64_t seed,
                                     int rays, bool& agree) const {
    return surface_visible_fraction(geo_, EmitterSurface{g.patches, g.cdf, g.region}, p, n, seed,
                                    rays, agree);
}

void DirectLight::factors(const Vec3& p, const Vec3& n, int skip_region, uint64_t seed,
                          int vis_rays, std::vector<std::pair<int, double>>& out, size_t* rays,
                          const Vec3* from, const PenumbraTarget* target,
                          std::vector<double>* var) const {
    const PatchMesh& m = geo_.mesh();
    const Vec3 o = from ? *from : p;  // where the shadow rays leave
    const bool unoccluded = (use_convexity_ && geo_.sees_all_unoccluded(o));
    Box3 pb;  // the shadow rays' origin, as a box for the shaft tests
    pb.extend(o);
    size_t first = out.size();
    for (size_t gi = 0; gi < groups_.size(); ++gi) {
        const Group& g = groups_[gi];
        if (g.region == skip_region) continue;
        // The whole group below the point's horizon: nothing to do.
        if (dot(g.centre - p, n) < -g.radius) continue;
        if (shut_away(g, pb)) continue;
        size_t start = out.size();
        for (int e : g.patches) {
            const Vec3 tri[3] = {m.vertex(uint32_t(e), 0), m.vertex(uint32_t(e), 1),
                                 m.vertex(uint32_t(e), 2)};
            double f = point_to_polygon_factor(p, n, tri, 3);
            if (f > 0) out.push_back({e, f});
        }
        if (var) var->resize(out.size(), 0.0);
        if (out.size() == start || unoccluded) continue;
        if (shaft_clear(pb, g, skip_region)) continue;
        if (certainly_blocked(pb, o, g, skip_region, rays)) {
            out.resize(start);
            if (var) var->resize(start);
            continue;
        }
        bool agree;
        const uint64_t gseed = derive_key(seed, gi);
        double v = group_visibility(g, o, n, gseed, 2 * vis_rays, agree);
        if (rays) *rays += size_t(2 * vis_rays);
        if (target && !agree) {
            penumbra_to_target(o, n, gseed, *target, out, start, var, rays);
            continue;
        }
        if ((agree && !(confirm_hidden_ && v == 0)) || g.patches.size() == 1) {
            for (size_t k = start; k < out.size(); ++k) out[k].second *= v;
            continue;
        }
        // Penumbra, or every ray blocked: each patch of the group gets its own
        // shadow rays, unless one surface blocks the whole shaft to it (a
        // lamp's leaves in a room diagonal to the point's: no single wall
        // blocks the shaft to the whole lamp, but one does to each leaf).
        for (size_t k = start; k < out.size(); ++k) {
            const uint32_t e = uint32_t(out[k].first);
            Box3 eb;
            for (int c = 0; c < 3; ++c) eb.extend(m.vertex(e, c));
            if (v == 0 &&
                certainly_blocked(pb, o, m.centroid[e], eb, g.region, skip_region, rays)) {
                out[k].second = 0;
                continue;
            }
            out[k].second *= visible_fraction(geo_, o, n, out[k].first, vis_rays,
                                              derive_key(gseed ^ 1, uint64_t(out[k].first)));
            if (rays) *rays += size_t(vis_rays);
        }
    }
    (void)first;
}

void DirectLight::penumbra_to_target(const Vec3& o, const Vec3& n, uint64_t gseed,
                                     const PenumbraTarget& t,
                                     std::vector<std::pair<int, double>>& out, size_t start,
                                     std::vector<double>* var, size_t* rays) const {
    const PatchMesh& m = geo_.mesh();
    const size_t P = out.size() - start;
    std::vector<VisibilityReplicates> est;
    est.reserve(P);
    std::vector<double> y(P);  // Y(M_e) F_e: each patch's unoccluded share
    double unoccluded = 0;
    for (size_t q = 0; q < P; ++q) {
        const int e = out[start + q].first;
        est.emplace_back(geo_, o, n, e, derive_key(gseed ^ 1, uint64_t(e)));
        est.back().extend(t.first_rays);
        y[q] = luminance_y(m.exitance[size_t(e)]) * out[start + q].second;
        unoccluded += y[q];
    }
    // No finer than one ray's share of the patch: the copies' spread says
    // nothing of a sliver none of them met (where every ray agreed it is 0),
    // and few points a copy give few distinct counts (16 a copy behind the
    // Cornell box's short block: each copy saw 1 of 16, V 0.067 +- 0.0003,
    // where 4096 rays read 0.087).
    auto se = [&](size_t q) { return std::max(est[q].std_error(), 1.0 / est[q].rays()); };
    for (;;) {
        double e = 0, v2 = 0, worst_v2 = 0;
        size_t worst = P;
        for (size_t q = 0; q < P; ++q) {
            e += y[q] * est[q].mean();
            const double vq = y[q] * y[q] * se(q) * se(q);
            v2 += vq;
            if (vq > worst_v2 && 2 * est[q].rays() <= t.max_rays) worst_v2 = vq, worst = q;
        }
        const double goal = t.rel * std::max(e, t.floor * unoccluded);
        if (v2 <= goal * goal || worst == P) break;
        est[worst].extend(2 * est[worst].rays());
    }
    for (size_t q = 0; q < P; ++q) {
        double& f = out[start + q].second;
        if (var) (*var)[start + q] = f * se(q) * f * se(q);
        f *= est[q].mean();
        if (rays) *rays += size_t(est[q].rays());
    }
}

void DirectLight::receiver_factors(const std::vector<Vec3>& points, const Vec3& n, int skip_region,
                                   uint64_t seed, int vis_rays, std::vector<double>& acc,
                                   std::vector<int>& touched, size_t* rays,
                                   size_t vis_points) const {
    const PatchMesh& m = geo_.mesh();
    const size_t K = points.size();
    const size_t Kv = vis_points > 0 ? std::min(vis_points, K) : K;
    Vec3 centre;
    for (const Vec3& p : points) centre += p / double(K);
    double spread = 0;  // radius of the receiver's points around their centre
    for (const Vec3& p : points) spread = std::max(spread, length(p - centre));
    // f[k * P + q]: point k to the group's patch q; use[q]: points of patch q.
    // Per thread, reused: receiver_factors runs once per receiver patch.
    thread_local std::vector<double> f;
    thread_local std::vector<uint32_t> use;
    Box3 pb;  // the receiver's points
    for (const Vec3& p : points) pb.extend(p);
    for (size_t gi = 0; gi < groups_.size(); ++gi) {
        const Group& g = groups_[gi];
        if (g.region == skip_region) continue;
        if (shut_away(g, pb)) continue;
        bool above = false;  // some point sees part of the group above its horizon
        for (size_t k = 0; k < K && !above; ++k) above = dot(g.centre - points[k], n) >= -g.radius;
        if (!above) continue;
        // Nothing can block (a convex room, a clear shaft), or a wall certainly
        // does: decided before any closed form is evaluated.
        bool unblocked = true;
        for (size_t k = 0; k < K; ++k)
            unblocked = unblocked && (use_convexity_ && geo_.sees_all_unoccluded(points[k]));
        if (!unblocked) unblocked = shaft_clear(pb, g, skip_region);
        if (!unblocked && certainly_blocked(pb, centre, g, skip_region, rays)) continue;
        const size_t P = g.patches.size();
        f.assign(K * P, 0.0);
        // Points per emitter patch: all of them where the patch is near the
        // receiver, a prefix of the stratified sequence (4 or K/4 points, themselves
        // stratified) where the factor varies little across the receiver: a
        // luminous ceiling of hundreds of patches would otherwise cost
        // K x P closed forms per receiver for no gain.
        use.assign(P, uint32_t(K));
        if ((K & (K - 1)) == 0 && K >= 16)
            for (size_t q = 0; q < P; ++q) {
                double d = length(m.centroid[g.patches[q]] - centre),
                       s = spread + g.patch_radius[q];
                if (d > 8 * s)
                    use[q] = 4;
                else if (d > 3 * s)
                    use[q] = uint32_t(K / 4);
            }
        bool any = false;
        for (size_t k = 0; k < K; ++k) {
            if (dot(g.centre - points[k], n) < -g.radius) continue;
            for (size_t q = 0; q < P; ++q) {
                if (k >= use[q]) continue;
                int e = g.patches[q];
                const Vec3 tri[3] = {m.vertex(uint32_t(e), 0), m.vertex(uint32_t(e), 1),
                                     m.vertex(uint32_t(e), 2)};
                double v = point_to_polygon_factor(points[k], n, tri, 3);
                f[k * P + q] = v;
                any = any || v > 0;
            }
        }
        if (!any) continue;
        const uint64_t gseed = derive_key(seed, gi);
        // Coarse visibility: one ray from each point to a stratified point of the region.
        int blocked = 0, clear = 0;
        double passed = 0;  // the rays' sum of what got through (clear glass: its transmittance)
        if (!unblocked) {
            // At least 64 coarse rays, cycling over the (visibility) points, before
            // a unanimous answer is trusted: where the true visible fraction is
            // T, trusting N unanimous rays biases that receiver by T^N (1 - T)
            // at most, 2.2% at N = 16 (T = 0.94) and 0.6% at N = 64 (docs/accuracy.md,
            // `radsim bench direct`).
            const size_t coarse = std::max<size_t>(Kv, 64);
            for (size_t k = 0; k < coarse; ++k) {
                bool agree;
                double v = group_visibility(g, points[k % K], n, derive_key(gseed, k), 1, agree);
                (v > 0 ? clear : blocked)++;
                passed += v;
            }
            if (rays) *rays += coarse;
        }
        // Behind clear glass (rays through it pass less than all) the
        // receiver is treated as partly visible too: the panes' transmittance
        // varies with the angle across it.
        const bool partial = !unblocked && clear > 0 && (blocked > 0 || passed < clear);
        if (partial) {
            // Partly visible: per emitter patch, Lambert's closed forms at all its
            // points times the visible fraction measured at the first Kv points
            // (a ratio estimator, the closed forms as control variate): shadow
            // rays are what costs, and the closed forms alone carry the factor's
            // variation across the receiver. A per-point group sample that
            // happens to be unanimous is not trusted: it biases the factor
            // (test AccurateKernelThroughAPartialShadow).
            for (size_t q = 0; q < P; ++q) {
                const size_t uq = use[q];
                double all = 0;
                for (size_t k = 0; k < uq; ++k) all += f[k * P + q];
                if (all <= 0) continue;
                const int e = g.patches[q];
                const Vec3 tri[3] = {m.vertex(uint32_t(e), 0), m.vertex(uint32_t(e), 1),
                                     m.vertex(uint32_t(e), 2)};
                double seen = 0, vis = 0;
                size_t cast = 0;
                auto look = [&](size_t k, double v) {
                    vis += v * visible_fraction(geo_, points[k], n, e, vis_rays,
                                                derive_key(derive_key(gseed ^ 1, uint64_t(e)), k));
                    seen += v;
                    ++cast;
                };
                // The visibility points are the first Kv, also where the closed
                // forms took a shorter prefix (a far patch: its factor varies
                // little, its shadow edge across the receiver does not).
                for (size_t k = 0; k < Kv; ++k) {
                    double v =
                        k < uq ? f[k * P + q] : point_to_polygon_factor(points[k], n, tri, 3);
                    if (v > 0) look(k, v);
                }
                // None of them sees the patch: the first Kv of those that do.
                for (size_t k = Kv; k < uq && cast < Kv; ++k)
                    if (f[k * P + q] > 0) look(k, f[k * P + q]);
                if (rays) *rays += cast * size_t(vis_rays);
                if (seen <= 0) continue;
                const double value =
                    all * (vis / seen) * double(K) / double(uq);  // the caller divides by K
                if (value <= 0) continue;
                if (acc[e] == 0) touched.push_back(e);
                acc[e] += value;
            }
            continue;
        }
        const double vis_group = (!unblocked && clear == 0) ? 0.0 : 1.0;
        if (vis_group == 0) continue;
        for (size_t k = 0; k < K; ++k)
            for (size_t q = 0; q < P; ++q) {
                const double v = f[k * P + q];
                if (v <= 0) continue;  // also every k >= use[q]
                const int e = g.patches[q];
                if (acc[e] == 0) touched.push_back(e);
                acc[e] += v * double(K) / double(use[q]);  // the caller divides by K
            }
    }
}

DirectLight::Scratch DirectLight::make_scratch() const {
    Scratch s;
    s.sum.assign(geo_.mesh().size(), 0.0);
    return s;
}

void DirectLight::patch_factors(int r, int points, uint64_t seed, int vis_rays, Scratch& s,
                                size_t* rays, int vis_points) const {
    const PatchMesh& m = geo_.mesh();
    const Scramble2 scramble = scrambles(stream_key(seed, Stream::ReceiverPoints, uint64_t(r)));
    s.points.clear();
    for (int k = 0; k < points; ++k) {
        double u1, u2;
        sample_02(uint32_t(k), scramble, u1, u2);
        s.points.push_back(geo_.offset(geo_.sample_point(r, u1, u2), r));
    }
    receiver_factors(s.points, m.normal[r], m.region[r],
                     stream_key(seed, Stream::ReceiverVisibility, uint64_t(r)), vis_rays, s.sum,
                     s.touched, rays, size_t(std::max(vis_points, 0)));
}

double DirectLight::nearest_distance(const Vec3& p) const {
    double d = HUGE_VAL;
    for (const Group& g : groups_) d = std::min(d, std::max(0.0, length(p - g.centre) - g.radius));
    return d;
}

Rgb DirectLight::irradiance(const Vec3& p, const Vec3& n, uint64_t seed, int vis_rays, size_t* rays,
                            const Vec3* from, const PenumbraTarget* target,
                            double* std_error_y) const {
    std::vector<std::pair<int, double>> f;
    std::vector<double> var;
    factors(p, n, -1, seed, vis_rays, f, rays, from, target, std_error_y ? &var : nullptr);
    Rgb e(0.0);
    double v2 = 0;
    // E = sum_e M_e F_{dA->e} V_e: each emitter's exitance times its visible
    // point-to-patch factor; the patches' V are independent estimates, so
    // their variances add, each times Y(M_e)².
    for (size_t k = 0; k < f.size(); ++k) {
        const Rgb& me = geo_.mesh().exitance[size_t(f[k].first)];
        e += me * f[k].second;
        if (std_error_y) v2 += luminance_y(me) * luminance_y(me) * var[k];
    }
    if (std_error_y) *std_error_y = std::sqrt(v2);
    return e;
}

}  // namespace radsim
