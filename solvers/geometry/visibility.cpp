#include "solvers/geometry/visibility.h"

#include <algorithm>
#include <cmath>

#include "core/sampling.h"

namespace radsim {

// A point a micrometre below a large emitter sends nearly grazing rays to most
// of its samples, and in single precision Embree reports some of them as hits
// on the emitter itself: those are not shadows. Only blocked rays are looked
// at again, so the common unblocked case costs one occlusion test.
bool blocked_short_of(const SceneGeometry& geo, const Ray& ray, int emitter_region) {
    if (!geo.tracer().occluded(ray)) return false;
    Hit h = geo.tracer().intersect(ray);
    return h.hit() && geo.mesh().region[geo.mesh().geom_patch[h.prim]] != emitter_region;
}

double visible_fraction(const SceneGeometry& geo, const Vec3& p, const Vec3& n, int e, int rays,
                        uint64_t seed) {
    const PatchMesh& m = geo.mesh();
    const Vec3 a = m.vertex(e, 0), b = m.vertex(e, 1), c = m.vertex(e, 2);
    const Vec3 ne = m.normal[e];
    const Scramble2 scramble = scrambles(seed);
    double wsum = 0, vsum = 0;
    for (int k = 0; k < rays; ++k) {
        double u1, u2;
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
        if (!blocked_short_of(geo, ray, m.region[e])) vsum += w;
    }
    return wsum > 0 ? vsum / wsum : 1.0;
}

double surface_visible_fraction(const SceneGeometry& geo, const EmitterSurface& s, const Vec3& p,
                                const Vec3& n, uint64_t seed, int rays, bool& agree) {
    const PatchMesh& m = geo.mesh();
    const uint32_t s1 = uint32_t(mix64(seed));
    const Scramble2 on_patch = scrambles(derive_key(seed, 1));
    double wsum = 0, vsum = 0;
    int blocked = 0, clear = 0;
    for (int k = 0; k < rays; ++k) {
        // Stratified: the first coordinate picks the patch by area, then a point on it.
        double u = van_der_corput(uint32_t(k), s1);
        size_t idx = size_t(std::lower_bound(s.cdf.begin(), s.cdf.end(), u) - s.cdf.begin());
        int e = s.patches[std::min(idx, s.patches.size() - 1)];
        double u1, u2;
        sample_02(uint32_t(k), on_patch, u1, u2);
        Vec3 q = geo.sample_point(e, u1, u2);
        Vec3 d = q - p;
        double r2 = length2(d);
        double cp = dot(d, n), ce = -dot(d, m.normal[e]);
        if (!(r2 > 0) || cp <= 0 || ce <= 0) continue;
        double w = cp * ce / (r2 * r2);
        wsum += w;
        double len = std::sqrt(r2);
        Ray ray{p, d, 0, 1 - geo.epsilon() / len};
        if (ray.tfar <= 0 || !blocked_short_of(geo, ray, s.region)) {
            vsum += w;
            ++clear;
        } else {
            ++blocked;
        }
    }
    agree = blocked == 0 || clear == 0;
    return wsum > 0 ? vsum / wsum : 1.0;
}

}  // namespace radsim
