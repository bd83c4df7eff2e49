#include "solvers/lights/light_sampler.h"

#include <algorithm>

#include "core/photometry.h"
#include "core/sampling.h"

namespace radsim {

LightSampler::LightSampler(const PatchMesh& mesh, bool power)
    : mesh_(mesh), pmf_(mesh.size(), 0.0) {
    std::vector<double> w;
    for (size_t i = 0; i < mesh.size(); ++i) {
        const Rgb& m = mesh.exitance[i];
        double s = std::max(0.0, m.r) + std::max(0.0, m.g) + std::max(0.0, m.b);
        double wi = power ? mesh.area[i] * s : 1.0;
        if (s > 0 && mesh.area[i] > 0 && wi > 0) {
            emitters_.push_back(int(i));
            w.push_back(wi);
        }
    }
    double total = 0;
    for (double x : w) total += x;
    cdf_.assign(w.size() + 1, 0.0);
    for (size_t i = 0; i < w.size(); ++i) {
        cdf_[i + 1] = cdf_[i] + w[i] / total;
        pmf_[size_t(emitters_[i])] = w[i] / total;
    }
    if (!w.empty()) cdf_.back() = 1.0;
}

LightSampler::Choice LightSampler::sample(double u) const {
    if (emitters_.empty()) return {};
    // First i with cdf_[i + 1] > u; entries have positive weight, so no empty bin is chosen.
    auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), u);
    size_t i = std::min(size_t(it - (cdf_.begin() + 1)), emitters_.size() - 1);
    int p = emitters_[i];
    return {p, pmf_[size_t(p)]};
}

LightSample LightSampler::sample_point(double u_select, double u1, double u2) const {
    LightSample s;
    Choice c = sample(u_select);
    if (c.patch < 0) return s;
    const uint32_t e = uint32_t(c.patch);
    s.patch = c.patch;
    s.pmf = c.pmf;
    s.p = triangle_point(mesh_.vertex(e, 0), mesh_.vertex(e, 1), mesh_.vertex(e, 2), u1, u2);
    s.n = mesh_.normal[e];
    s.radiance = mesh_.exitance[e] * kInvPi;
    s.pdf_area = c.pmf / mesh_.area[e];
    return s;
}

}  // namespace radsim
