#include "solvers/lights/next_event.h"

#include <cmath>

#include "core/photometry.h"

namespace radsim {

Rgb sample_direct(const SceneGeometry& geo, const LightSampler& lights, int patch, const Vec3& p,
                  Rng& rng, bool mis, size_t& rays, const Rgb* albedo) {
    const PatchMesh& m = geo.mesh();
    double us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
    LightSample ls = lights.sample_point(us, u1, u2);
    if (ls.patch < 0 || ls.patch == patch) return Rgb(0.0);
    const Vec3 n = m.normal[size_t(patch)];
    Vec3 d = ls.p - p;
    double dist2 = length2(d);
    if (!(dist2 > 0)) return Rgb(0.0);
    Vec3 wi = d / std::sqrt(dist2);
    double cos_s = dot(n, wi), cos_l = -dot(ls.n, wi);
    if (cos_s <= 0 || cos_l <= 0) return Rgb(0.0);
    Rgb pass(1.0);
    if (!geo.convex()) {
        // Both ends pushed off their surfaces; a convex enclosure needs no test.
        // Clear glass on the way passes its transmittance.
        Vec3 o = geo.offset(p, patch), q = ls.p + ls.n * geo.epsilon();
        Vec3 oq = q - o;
        double len = length(oq);
        Ray shadow{o, oq / len, 0.0, len - geo.epsilon()};
        ++rays;
        if (shadow.tfar > 0) pass = geo.segment_transmittance(shadow);
        if (pass.is_zero()) return Rgb(0.0);
    }
    // Solid-angle density of the light sample: p_A r² / cos_l.
    double pdf_w = ls.pdf_area * dist2 / cos_l;
    double w = mis ? power_heuristic(pdf_w, cosine_hemisphere_pdf(cos_s)) : 1.0;
    const Rgb& f = albedo ? *albedo : m.reflectance[size_t(patch)];
    return pass * ls.radiance * f * (kInvPi * cos_s * w / pdf_w);
}

}  // namespace radsim
