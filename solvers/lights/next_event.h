// Next-event estimation (Veach 1997, ch. 9; pbrt-v4 "SampleLd"): one emitter
// sample from the light sampler, a shadow ray, and Veach's power heuristic
// against cosine sampling. Shared by the path tracer, the final gather and the
// sensors' near-field gather.
#pragma once
#include <cstddef>

#include "core/sampling.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/light_sampler.h"

namespace radsim {

// Veach's power heuristic (beta = 2) for the strategy with density a against b (Veach 1997,
// Eq. 9.13).
inline double power_heuristic(double a, double b) {
    double a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0;
}

// One-sample next-event estimate of the reflected direct radiance at point p
// of patch `patch` (Lambertian, rho/pi): L_e f cos_s / p_omega, times the
// power-heuristic weight against cosine sampling when `mis`. `rays` counts the shadow ray.
// `albedo`, where given, stands for the patch's rho (a lobe's weight: diffusing glazing's
// transmission, out of its twin's face).
Rgb sample_direct(const SceneGeometry& geo, const LightSampler& lights, int patch, const Vec3& p,
                  Rng& rng, bool mis, size_t& rays, const Rgb* albedo = nullptr);

}  // namespace radsim
