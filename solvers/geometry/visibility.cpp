#include "solvers/geometry/visibility.h"

#include <algorithm>
#include <cmath>

#include "core/sampling.h"

namespace radsim {

namespace {

// Whether the segment of `ray` really crosses triangle (a, b, c), in double
// precision: its crossing of the triangle's plane lies within [tnear, tfar]
// and no more than `slack` outside the triangle's edges. Embree tests in
// single precision, and a ray that runs a fraction of a millimetre under a
// ceiling towards a lamp set in it crosses the ceiling's plane at the lamp,
// yet the float ray, its origin rounded by up to half an ulp across that
// plane (1.2e-7 m at z = 2.45), reaches the plane up to (ulp / height) of its
// length early, on the ceiling beside the lamp's edge.
bool really_crosses(const Ray& ray, const Vec3& a, const Vec3& b, const Vec3& c, double slack) {
    const Vec3 nt = cross(b - a, c - a);
    const double nl = length(nt), dn = dot(ray.dir, nt);
    if (!(nl > 0) || dn == 0) return true;  // degenerate or parallel: keep Embree's answer
    const double t = dot(a - ray.org, nt) / dn;
    if (!(t >= ray.tnear && t <= ray.tfar)) return false;
    const Vec3 x = ray.org + ray.dir * t;
    const Vec3 v[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
        const Vec3 e = v[(k + 1) % 3] - v[k];
        const double el = length(e);
        // Signed distance of x from edge k inside the plane, positive inside.
        if (el > 0 && dot(cross(e, x - v[k]), nt) / (nl * el) < -slack) return false;
    }
    return true;
}

}  // namespace

// Shadow rays end short of the emitter; a hit Embree reports is a shadow only
// when it is not on the emitter's own region (grazing rays from a point a
// micrometre below a large emitter self-hit in single precision) and the
// segment really crosses that triangle in double precision (really_crosses:
// else light beside a lamp in a ceiling, close to its plane, loses the rays
// to its near edge). A hit that is neither is looked past. Only blocked rays
// are looked at again, so the common unblocked case costs one occlusion test.
double passed_short_of(const SceneGeometry& geo, const Ray& ray, int emitter_region) {
    if (!geo.tracer().occluded(ray)) return 1;
    const PatchMesh& m = geo.mesh();
    constexpr int kLookPast = 4;  // false hits come at most one per plane the ray grazes
    Ray r = ray;
    double pass = 1;
    for (int looked = 0, panes = 0;;) {
        const Hit h = geo.tracer().intersect(r);
        if (!h.hit()) return pass;
        const uint32_t p = m.geom_patch[size_t(h.prim)];
        if (m.region[p] != emitter_region && really_crosses(ray, m.vertex(p, 0), m.vertex(p, 1),
                                                            m.vertex(p, 2), geo.point_epsilon())) {
            // A pane of clear glass passes its share at this angle (grey).
            if (!m.clear(p) || ++panes > SceneGeometry::kMaxPanes) return 0;
            pass *= geo.transmission(int(p), ray.dir).sum() / 3;
        } else if (++looked > kLookPast) {
            return 0;
        }
        // Past it: the next float above its t, so that Embree does not return it again.
        r.tnear = double(std::nextafter(float(h.t), HUGE_VALF));
        if (!(r.tnear < r.tfar)) return pass;
    }
}

bool blocked_short_of(const SceneGeometry& geo, const Ray& ray, int emitter_region) {
    return passed_short_of(geo, ray, emitter_region) == 0;
}

namespace {

// Adds points [k0, k1) of the scrambled (0,2)-sequence on triangle e to the
// ratio estimator's sums: w = cos cos / r² and w V.
void tally_triangle(const SceneGeometry& geo, const Vec3& p, const Vec3& n, int e,
                    const Scramble2& scramble, int k0, int k1, double& wsum, double& vsum,
                    bool owen = false) {
    const PatchMesh& m = geo.mesh();
    const Vec3 a = m.vertex(e, 0), b = m.vertex(e, 1), c = m.vertex(e, 2);
    const Vec3 ne = m.normal[e];
    for (int k = k0; k < k1; ++k) {
        double u1, u2;
        if (owen)
            sample_02_owen(uint32_t(k), scramble, u1, u2);
        else
            sample_02(uint32_t(k), scramble, u1, u2);
        Vec3 q = triangle_point(a, b, c, u1, u2);
        Vec3 d = q - p;
        double r2 = length2(d);
        if (!(r2 > 0)) continue;
        double cp = dot(d, n), ce = -dot(d, ne);
        if (cp <= 0 || ce <= 0) continue;
        double w = cp * ce / (r2 * r2);
        wsum += w;
        // The segment from p to just short of the emitter: hits there are the emitter itself.
        double len = std::sqrt(r2);
        Ray ray{p, d, 0, 1 - geo.epsilon() / len};
        vsum += w * passed_short_of(geo, ray, m.region[e]);
    }
}

}  // namespace

double visible_fraction(const SceneGeometry& geo, const Vec3& p, const Vec3& n, int e, int rays,
                        uint64_t seed) {
    double wsum = 0, vsum = 0;
    tally_triangle(geo, p, n, e, scrambles(seed), 0, rays, wsum, vsum);
    return wsum > 0 ? vsum / wsum : 1.0;
}

VisibilityReplicates::VisibilityReplicates(const SceneGeometry& geo, const Vec3& p, const Vec3& n,
                                           int e, uint64_t seed)
    : geo_(&geo), p_(p), n_(n), e_(e) {
    for (int r = 0; r < kCopies; ++r) scramble_[r] = scrambles(derive_key(seed, uint64_t(r)));
}

void VisibilityReplicates::extend(int rays) {
    const int next = std::max(per_copy_ + 1, (rays + kCopies - 1) / kCopies);
    for (int r = 0; r < kCopies; ++r)
        tally_triangle(*geo_, p_, n_, e_, scramble_[r], per_copy_, next, wsum_[r], vsum_[r], true);
    per_copy_ = next;
    // Each copy's ratio estimate; a copy whose points all lie below a horizon
    // (w = 0) sees the triangle edge-on: it counts as visible, as in
    // visible_fraction.
    double v[kCopies], mean = 0;
    for (int r = 0; r < kCopies; ++r) mean += (v[r] = wsum_[r] > 0 ? vsum_[r] / wsum_[r] : 1.0);
    mean /= kCopies;
    double ss = 0;
    for (int r = 0; r < kCopies; ++r) ss += (v[r] - mean) * (v[r] - mean);
    mean_ = mean;
    std_error_ = std::sqrt(ss / (kCopies * (kCopies - 1)));
}

double surface_visible_fraction(const SceneGeometry& geo, const EmitterSurface& s, const Vec3& p,
                                const Vec3& n, uint64_t seed, int rays, bool& agree) {
    const PatchMesh& m = geo.mesh();
    const Scramble2 scramble = scrambles(derive_key(seed, 1));
    double wsum = 0, vsum = 0;
    int blocked = 0, clear = 0;
    for (int k = 0; k < rays; ++k) {
        // One stratified 2D point on the whole surface: its first coordinate
        // picks the patch by area and, rescaled within the patch's share,
        // is the point's first coordinate on it (sample reuse, as pbrt does).
        // A second digitally shifted sequence at the same index for the point
        // would differ from the first by a constant XOR, so that each patch's
        // points covered only a part of it: a half-hidden lamp read 0.46 or
        // 0.54 by the seed, with any number of rays.
        double u, u2;
        sample_02(uint32_t(k), scramble, u, u2);
        const size_t idx =
            std::min(size_t(std::lower_bound(s.cdf.begin(), s.cdf.end(), u) - s.cdf.begin()),
                     s.patches.size() - 1);
        const int e = s.patches[idx];
        const double lo = idx > 0 ? s.cdf[idx - 1] : 0.0, hi = s.cdf[idx];
        const double u1 = hi > lo ? std::clamp((u - lo) / (hi - lo), 0.0, 1.0 - 1e-12) : 0.5;
        Vec3 q = geo.sample_point(e, u1, u2);
        Vec3 d = q - p;
        double r2 = length2(d);
        double cp = dot(d, n), ce = -dot(d, m.normal[e]);
        if (!(r2 > 0) || cp <= 0 || ce <= 0) continue;
        double w = cp * ce / (r2 * r2);
        wsum += w;
        double len = std::sqrt(r2);
        Ray ray{p, d, 0, 1 - geo.epsilon() / len};
        const double pass = ray.tfar <= 0 ? 1.0 : passed_short_of(geo, ray, s.region);
        if (pass > 0) {
            vsum += w * pass;
            ++clear;
        } else {
            ++blocked;
        }
    }
    agree = blocked == 0 || clear == 0;
    return wsum > 0 ? vsum / wsum : 1.0;
}

}  // namespace radsim
