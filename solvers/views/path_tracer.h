// Unidirectional path tracing of the Lambertian patch scene: the reference
// that the radiosity solution and the final gather are checked against.
//
// Estimator (Veach 1997, ch. 9; pbrt-v4 "PathIntegrator"): at every vertex,
// next-event estimation with one emitter sample (solvers/light_sampler.h) and
// a cosine-weighted continuation; an emitter hit by the continuation is
// weighted against light sampling by the power heuristic (Veach Eq. 9.13,
// beta = 2), so each path is counted once. Russian roulette (Arvo & Kirk 1990)
// from the fourth vertex on, survival q = min(1, max_c throughput_c), dividing
// by q: unbiased. Emitters radiate L_e = M/pi from their front only.
//
// Every sample draws its numbers from its own PCG32 stream seeded by
// (seed, pixel, sample), so images are identical for any thread count.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>

#include "core/image.h"
#include "core/ray_tracer.h"
#include "core/sampling.h"
#include "core/scene.h"
#include "core/sky.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/next_event.h"
#include "solvers/lights/point_lights.h"

namespace radsim {

enum class PixelFilter {
    Box,   // uniform over the pixel: the pixel's mean radiance
    Tent,  // triangle of radius one pixel about the centre, importance-sampled
};

struct RenderOptions {
    int spp = 64;  // samples per pixel
    // Index of each pixel's first sample: a progressive pass continues the
    // sequence of the passes before it (render_progressive).
    uint32_t first_sample = 0;
    uint64_t seed = 1;
    bool russian_roulette = true;
    bool power_light_selection = true;  // emitter pmf ∝ emitted power, else uniform per patch
    bool next_event = true;             // false: BSDF sampling only (a cross-check of the MIS)
    int max_depth = 64;  // path vertices after the first hit: 0 emitters only, 1 direct light
    PixelFilter filter = PixelFilter::Box;
    // The scene's luminaires (point sources, solvers/lights/point_lights.h):
    // one, chosen by flux, lights every diffuse vertex; none when null.
    const PointLights* luminaires = nullptr;
    // The scene's sky (core/sky.h): what rays that leave the scene see.
    const Sky* sky = nullptr;
    // Photon mapping (photon_mapper.h): photon paths traced for the map,
    // and the nearest photons of each radiance estimate.
    size_t photons = 500000;
    int photon_lookup = 50;
    // Called after each finished 16×16 tile from a worker thread (must be thread-safe).
    std::function<void(size_t tiles_done, size_t tiles_total)> progress;
};

struct RenderStats {
    size_t samples = 0;          // camera samples traced
    size_t rays = 0;             // every ray: camera, continuation and shadow
    size_t invalid_samples = 0;  // non-finite estimates, dropped (a bug if ever non-zero)
    double seconds = 0;
    // Variance of the image's mean (over all pixels) per channel: the light
    // tracer's (a path lands in many pixels, so the pixels' variances do not
    // add up to it); negative where not estimated.
    Rgb mean_variance{-1.0};
};

// Path-traced radiance image, W/(m²·sr) per channel. With `variance`, also the
// per-pixel unbiased sample variance of one sample (divide by spp for the
// variance of the pixel mean).
Image render_path(const SceneGeometry& geo, const Camera& cam, const RenderOptions& opt,
                  RenderStats* stats = nullptr, Image* variance = nullptr);

// Irradiance at a floating sensor point (p, n) by path tracing: an
// independent reference for the radiosity sensors (tests and benchmarks).
// With `y_variance`, also the unbiased sample variance of one sample's
// luminance (divide by `samples` for the variance of the returned mean's).
Rgb path_traced_irradiance(const SceneGeometry& geo, const Vec3& p, const Vec3& n, int samples,
                           uint64_t seed, const RenderOptions& opt, size_t* rays = nullptr,
                           double* y_variance = nullptr);

// Pieces that the path tracer and the final gather share.
namespace render_detail {

// Offset in [-1, 1) with the tent density 1 - |x| (inverse CDF): the tent
// filter's pixel offsets.
inline double tent(double u) { return u < 0.5 ? std::sqrt(2 * u) - 1 : 1 - std::sqrt(2 - 2 * u); }

// Seed of the random stream of one camera sample.
inline uint64_t sample_seed(uint64_t seed, uint64_t pixel, uint64_t sample) {
    return stream_key(seed, Stream::CameraSample, pixel, sample);
}

// Radiance estimate of one camera ray; `rays` counts the rays it traces.
using RadianceFn = std::function<Rgb(const Ray& primary, Rng& rng, size_t& rays)>;

// Runs `radiance` for opt.spp jittered samples of every pixel, in 16×16 tiles
// in parallel, and averages. Polls stop_signal() per tile and throws
// Interrupted when a stop was requested.
Image render_image(const Camera& cam, const RenderOptions& opt, const RadianceFn& radiance,
                   RenderStats* stats, Image* variance);

}  // namespace render_detail

}  // namespace radsim
