// Emitter selection for next-event estimation: a discrete distribution over
// the emitting patches (uniform, or proportional to emitted power A·M), then a
// uniform point on the chosen triangle. Sampling is a CDF with binary search
// (pbrt-v4's PiecewiseConstant1D idea, discrete): O(log n), no allocation.
#pragma once
#include <cstdint>
#include <vector>

#include "core/patches.h"
#include "core/vec.h"

namespace radsim {

struct LightSample {
    int patch = -1;       // -1 when the scene has no emitter
    Vec3 p, n;            // point on the emitter and its front normal
    Rgb radiance;         // emitted radiance M/pi toward the front
    double pmf = 0;       // probability of having chosen this patch
    double pdf_area = 0;  // pmf / area: density of p per m²
};

class LightSampler {
  public:
    // power: pmf ∝ area × (M_r + M_g + M_b); otherwise uniform over emitting patches.
    explicit LightSampler(const PatchMesh& mesh, bool power = true);

    bool empty() const { return emitters_.empty(); }
    size_t count() const { return emitters_.size(); }
    const std::vector<int>& emitters() const { return emitters_; }

    struct Choice {
        int patch = -1;
        double pmf = 0;
    };
    // Patch chosen by u in [0, 1).
    Choice sample(double u) const;
    // Probability that sample() returns `patch` (0 for non-emitters).
    double pmf(int patch) const {
        return patch >= 0 && size_t(patch) < pmf_.size() ? pmf_[size_t(patch)] : 0.0;
    }
    // Chosen patch and a uniform point on it (u_select for the choice, u1, u2 for the point).
    LightSample sample_point(double u_select, double u1, double u2) const;

  private:
    const PatchMesh& mesh_;
    std::vector<int> emitters_;  // emitting patch ids, in mesh order
    std::vector<double> cdf_;    // cdf_[i] = P(choice < i); size count()+1, cdf_.back() == 1
    std::vector<double> pmf_;    // per mesh patch
};

}  // namespace radsim
