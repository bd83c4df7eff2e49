#include "solvers/lights/emission_sampler.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/photometry.h"

namespace radsim {

EmissionSampler::EmissionSampler(const SceneGeometry& geo, const PointLights* luminaires,
                                 bool power_selection)
    : geo_(geo), patches_(geo.mesh(), power_selection) {
    const PatchMesh& m = geo.mesh();
    for (int e : patches_.emitters()) {
        const Rgb& x = m.exitance[size_t(e)];
        patch_power_ +=
            m.area[size_t(e)] * (std::max(0.0, x.r) + std::max(0.0, x.g) + std::max(0.0, x.b));
    }
    if (luminaires && !luminaires->empty()) {
        lum_ = &luminaires->luminaires();
        std::map<const PhotometricWeb*, std::shared_ptr<const IntensitySampler>> by_web;
        lum_cdf_.assign(lum_->size() + 1, 0.0);
        for (size_t l = 0; l < lum_->size(); ++l) {
            const Luminaire& lum = (*lum_)[l];
            auto& d = by_web[lum.web.get()];
            if (!d) d = std::make_shared<IntensitySampler>(*lum.web);
            directions_.push_back(d);
            const double w = std::max(0.0, lum.lumens()) / kLuminousEfficacy;  // W per channel
            lum_cdf_[l + 1] = lum_cdf_[l] + w;
            lum_power_ += 3 * w;
        }
        if (lum_cdf_.back() > 0)
            for (double& c : lum_cdf_) c /= lum_cdf_.back();
        else
            lum_cdf_.clear();
        if (lum_cdf_.empty()) lum_power_ = 0;
    }
    if (power() > 0) patch_share_ = patch_power_ / power();
}

EmittedRay EmissionSampler::sample(Rng& rng) const {
    EmittedRay out;
    const double u_kind = rng.uniform(), u_pick = rng.uniform(), u1 = rng.uniform(),
                 u2 = rng.uniform(), u3 = rng.uniform(), u4 = rng.uniform();
    if (u_kind < patch_share_) {
        const LightSample ls = patches_.sample_point(u_pick, u1, u2);
        if (ls.patch < 0 || !(ls.pdf_area > 0)) return out;
        const Vec3 local = sample_cosine_hemisphere(u3, u4);
        if (local.z <= 0) return out;
        const double p_a = ls.pdf_area * patch_share_;
        // L_e cos / (p_A cos / pi) = pi L_e / p_A = M / p_A.
        out.power = ls.radiance * (kPi / p_a);
        out.point_weight = ls.radiance / p_a;
        out.patch = ls.patch;
        out.p = ls.p;
        out.ray = Ray{geo_.offset(ls.p, ls.patch), to_world(local, ls.n), 0.0, HUGE_VAL};
        out.valid = true;
        return out;
    }
    if (lum_cdf_.empty()) return out;
    auto it = std::upper_bound(lum_cdf_.begin() + 1, lum_cdf_.end(), u_pick);
    size_t l = std::min(size_t(it - (lum_cdf_.begin() + 1)), lum_->size() - 1);
    while (l + 1 < lum_->size() && !(lum_cdf_[l + 1] > lum_cdf_[l])) ++l;
    const Luminaire& lum = (*lum_)[l];
    const double pmf = (lum_cdf_[l + 1] - lum_cdf_[l]) * (1 - patch_share_);
    // A point of the luminous opening: the rectangle, or the disc by the
    // concentric map (Shirley & Chiu 1997).
    double a = u1 - 0.5, b = u2 - 0.5;
    if (lum.web->round) {
        const Vec3 d = sample_cosine_hemisphere(u1, u2);  // its x, y: the concentric disc point
        a = 0.5 * d.x;
        b = 0.5 * d.y;
    }
    const Vec3 q = lum.position + lum.x * (a * lum.web->length) + lum.y * (b * lum.web->width);
    // The direction: drawn by the web's intensity with fresh numbers.
    double pdf = 0;
    const Vec3 dl = directions_[l]->sample(rng.uniform(), u3, u4, &pdf);
    const Vec3 w = normalize(lum.x * dl.x + lum.y * dl.y + lum.z * dl.z);
    const double cd = lum.candela(w);
    if (!(pdf > 0) || !(cd > 0)) return out;
    out.power = Rgb(cd / kLuminousEfficacy / (pdf * pmf));
    out.point_weight = Rgb(1 / pmf);  // per unit radiant intensity
    out.luminaire = int(l);
    out.p = q;
    out.ray = Ray{q, w, geo_.point_epsilon(), HUGE_VAL};
    out.valid = true;
    return out;
}

double EmissionSampler::luminaire_direction_pdf(int l, const Vec3& w) const {
    const Luminaire& lum = (*lum_)[size_t(l)];
    return directions_[size_t(l)]->pdf(
        normalize(Vec3(dot(w, lum.x), dot(w, lum.y), dot(w, lum.z))));
}

double EmissionSampler::luminaire_intensity(int l, const Vec3& w) const {
    return (*lum_)[size_t(l)].candela(w) / kLuminousEfficacy;
}

}  // namespace radsim
