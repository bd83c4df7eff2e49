#include "solvers/hierarchical/mean_free_path.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/photometry.h"
#include "core/sampling.h"

namespace radsim {

double mean_free_path(const SceneGeometry& geo, int rays, uint64_t seed) {
    const PatchMesh& m = geo.mesh();
    if (m.size() == 0 || rays <= 0) return 0.0;
    std::vector<double> cdf(m.size());
    double total = 0;
    for (size_t i = 0; i < m.size(); ++i) cdf[i] = total += m.area[i];
    if (!(total > 0)) return 0.0;
    Rng rng = stream_rng(stream_key(seed, Stream::MeanFreePath));
    double sum = 0;
    int hits = 0;
    for (int j = 0; j < rays; ++j) {
        const double u = (j + rng.uniform()) / rays * total;
        const size_t p = size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
        const uint32_t i = uint32_t(std::min(p, m.size() - 1));
        const double u1 = rng.uniform(), u2 = rng.uniform();
        const Vec3 x = triangle_point(m.vertex(i, 0), m.vertex(i, 1), m.vertex(i, 2), u1, u2);
        const double w1 = rng.uniform(), w2 = rng.uniform();
        const Ray ray{geo.offset(x, int(i)),
                      to_world(sample_cosine_hemisphere(w1, w2), m.normal[i]), 0.0, HUGE_VAL};
        Hit hit;
        if (geo.trace(ray, &hit) == SceneGeometry::kMiss) continue;
        sum += hit.t;
        ++hits;
    }
    return hits > 0 ? sum / hits : 0.0;
}

namespace {

// Segment lengths of light walks, weighted by the light that walks them.
struct Segments {
    double weighted_length = 0, weight = 0;
    int count = 0;
    double mean() const { return weight > 0 ? weighted_length / weight : 0.0; }
};

// One walk from a source at o along unit d with weight w: to the surface
// met, then on from that surface's lit side in a cosine-distributed
// direction (a diffuse bounce, the radiosity assumption), counting the
// segments between surfaces (not the one from the source: its length is the
// luminaire's mounting height, not a distance over which surfaces exchange light).
void walk(const SceneGeometry& geo, Vec3 o, Vec3 d, double w, Rng& rng, Segments& acc) {
    const PatchMesh& m = geo.mesh();
    for (int k = 0; k <= kLightPathSegments; ++k) {
        Hit hit;
        const int id = geo.trace(Ray{o, d, 0.0, HUGE_VAL}, &hit);
        if (id == SceneGeometry::kMiss) return;
        if (k > 0) {
            acc.weighted_length += w * hit.t;
            acc.weight += w;
            ++acc.count;
        }
        if (id < 0) return;  // the back of a one-sided surface absorbs it
        Vec3 n = m.normal[size_t(id)];
        if (dot(n, d) > 0) n = -n;
        o = o + d * hit.t + n * geo.epsilon();
        const double u1 = rng.uniform(), u2 = rng.uniform();
        d = to_world(sample_cosine_hemisphere(u1, u2), n);
    }
}

}  // namespace

double light_free_path(const SceneGeometry& geo, const std::vector<Luminaire>& luminaires, int rays,
                       uint64_t seed) {
    const PatchMesh& m = geo.mesh();
    // The emitting patches (twins, the backs of two-sided emitters, too) by power.
    std::vector<double> cdf;
    std::vector<uint32_t> emitter;
    double patch_power = 0;  // W
    for (size_t i = 0; i < m.size(); ++i) {
        const double p = m.area[i] * m.exitance[i].sum() / 3;
        if (!(p > 0)) continue;
        cdf.push_back(patch_power += p);
        emitter.push_back(uint32_t(i));
    }
    double luminaire_power = 0;  // W, by the spec's 179 lm/W
    for (const Luminaire& l : luminaires) luminaire_power += l.lumens() / kLuminousEfficacy;
    const int walks = std::max(1, rays / (kLightPathSegments + 1));
    const bool both = patch_power > 0 && luminaire_power > 0;
    Rng rng = stream_rng(stream_key(seed, Stream::MeanFreePath, 1));
    Segments from_patches, from_luminaires;
    if (patch_power > 0) {
        const int n = both ? walks / 2 : walks;
        for (int j = 0; j < n; ++j) {
            const double u = (j + rng.uniform()) / n * patch_power;
            const size_t k =
                std::min(size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin()),
                         emitter.size() - 1);
            const uint32_t i = emitter[k];
            const double u1 = rng.uniform(), u2 = rng.uniform();
            const Vec3 x = triangle_point(m.vertex(i, 0), m.vertex(i, 1), m.vertex(i, 2), u1, u2);
            const double w1 = rng.uniform(), w2 = rng.uniform();
            walk(geo, x + m.normal[i] * geo.epsilon(),
                 to_world(sample_cosine_hemisphere(w1, w2), m.normal[i]), 1.0, rng, from_patches);
        }
    }
    if (luminaire_power > 0) {
        const int n = both ? walks - walks / 2 : walks;
        for (int j = 0; j < n; ++j) {
            // A luminaire by flux, a uniform direction weighted by its intensity.
            double u = (j + rng.uniform()) / n * luminaire_power;
            size_t k = 0;
            while (k + 1 < luminaires.size() && u > luminaires[k].lumens() / kLuminousEfficacy)
                u -= luminaires[k++].lumens() / kLuminousEfficacy;
            const double z = 1 - 2 * rng.uniform(), phi = 2 * kPi * rng.uniform();
            const double r = std::sqrt(std::fmax(0.0, 1 - z * z));
            const Vec3 d{r * std::cos(phi), r * std::sin(phi), z};
            const double w = luminaires[k].candela(d) / std::max(luminaires[k].lumens(), 1e-300);
            if (w > 0) walk(geo, luminaires[k].position, d, w, rng, from_luminaires);
        }
    }
    if (from_patches.count + from_luminaires.count < 256) return 0.0;
    const double total = (from_patches.weight > 0 ? patch_power : 0) +
                         (from_luminaires.weight > 0 ? luminaire_power : 0);
    return (from_patches.weight > 0 ? patch_power * from_patches.mean() : 0) / total +
           (from_luminaires.weight > 0 ? luminaire_power * from_luminaires.mean() : 0) / total;
}

}  // namespace radsim
