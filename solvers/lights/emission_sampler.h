// Where light paths start (light tracing and the light half of bidirectional
// paths; Veach 1997, §10.2, "particle tracing"): a source chosen in
// proportion to its power among the emitting patches (solvers/lights/
// light_sampler.h) and the luminaires (by flux), a point on it, and a
// direction: cosine-weighted from a patch (its L_e cos is then constant
// over the hemisphere), by the web's intensity from a luminaire
// (intensity_sampler.h). The path's initial weight is the emitted radiance
// over the joint density of the point and the direction,
//   alpha_0 = L_e(x, w) cos(theta) / (p_A(x) p(w)),
// in watts: with power-proportional choice every path starts with the
// scene's total power, and N paths estimate a measurement as
// (1/N) sum of alpha times the measurement's importance.
// A luminaire's light leaves a uniform point of its luminous opening (the
// web's width and length; a disc when round) with the web's far-field
// intensity, the limit of the near-field grid that point_lights.h uses.
#pragma once
#include <memory>
#include <vector>

#include "core/luminaire.h"
#include "core/ray_tracer.h"
#include "core/sampling.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/intensity_sampler.h"
#include "solvers/lights/light_sampler.h"
#include "solvers/lights/point_lights.h"

namespace radsim {

struct EmittedRay {
    bool valid = false;
    Ray ray;             // leaving the source (unit direction)
    Rgb power;           // alpha_0, W: what the path carries on leaving
    int patch = -1;      // the emitting patch, -1 for a luminaire
    int luminaire = -1;  // the luminaire, -1 for a patch
    Vec3 p;              // the point on the source (before any offset)
    // The source's point alone, for joining it to a vertex or the camera:
    // a patch's L_e / p_A(x) (radiance over the point's density), a
    // luminaire's 1 / p (its choice), to be multiplied by its radiant
    // intensity towards the vertex.
    Rgb point_weight;
};

class EmissionSampler {
  public:
    // power_selection: patches by their power (else uniformly, as
    // LightSampler does); luminaires always by flux.
    EmissionSampler(const SceneGeometry& geo, const PointLights* luminaires,
                    bool power_selection = true);

    bool empty() const { return !(patch_share_ > 0) && lum_cdf_.empty(); }
    // Emitted power, W summed over the three channels.
    double power() const { return patch_power_ + lum_power_; }

    EmittedRay sample(Rng& rng) const;

    // The densities sample() draws with, for weighing strategies against
    // each other (bidirectional paths): of a point on emitting patch
    // `patch` per m² (0 for a patch that does not emit), and of the unit
    // direction w (scene frame) per steradian from luminaire l.
    double patch_pdf(int patch) const {
        return patch_share_ * patches_.pmf(patch) / geo_.mesh().area[size_t(patch)];
    }
    double luminaire_direction_pdf(int l, const Vec3& w) const;
    // The luminaire's intensity towards w as radiant intensity, W/sr per channel.
    double luminaire_intensity(int l, const Vec3& w) const;

  private:
    const SceneGeometry& geo_;
    LightSampler patches_;
    const std::vector<Luminaire>* lum_ = nullptr;
    std::vector<double> lum_cdf_;  // by flux; size luminaires + 1
    std::vector<std::shared_ptr<const IntensitySampler>> directions_;  // per luminaire (per web)
    double patch_power_ = 0, lum_power_ = 0;
    double patch_share_ = 0;  // probability that a path starts at a patch
};

}  // namespace radsim
