// Light tracing: the adjoint of path tracing (Arvo 1986 "backward ray
// tracing"; Dutré, Bekaert & Bala, "Advanced Global Illumination", §5.7;
// Veach 1997, §10.2; pbrt-v3's LightTracer, the t = 1 strategies of
// bidirectional path tracing). Paths start at the emitters and luminaires
// (solvers/lights/emission_sampler.h) carrying power alpha, scatter
// diffusely (cosine-weighted, alpha *= rho) with Russian roulette from the
// fourth vertex on, and every vertex is joined to the pinhole by a shadow
// ray. A pixel j that measures the mean radiance over its area of the image
// plane has the importance
//   W_j(w) = 1 / (ds_x ds_y cos^4 theta)
// (ds the pixel's size on the plane at unit distance, theta the angle off
// the view axis), so a vertex x seen through pixel j adds
//   alpha (rho / pi) T (cos_x cos theta / d^2) W_j
//     = alpha (rho / pi) T cos_x / (d^2 ds_x ds_y cos^3 theta)
// (T the transmittance of clear glass on the way), and an emitter's own
// point adds L_e / p_A(x) in place of alpha rho / pi. The image is the sum
// over N = width x height x spp paths divided by N: the same measurement as
// render_path's, by the other half of the paths, so each can check the other.
// It wins where the light is small and bright and the camera's paths rarely
// find it; it does not start paths at the sky (the render refuses such
// scenes for this method).
//
// Paths are traced in blocks of fixed size, and the blocks' splats are added
// in block order, so the image is the same for any thread count.
#pragma once
#include "core/image.h"
#include "core/scene.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/views/path_tracer.h"

namespace radsim {

// The light-traced radiance image, W/(m²·sr) per channel. With `variance`,
// the per-pixel variance as render_path gives it (divide by spp for the
// variance of the pixel): from each path's total contribution to the pixel,
// whose variance divided by the number of paths is the pixel's.
// opt.luminaires (when given) emit as well; opt.sky must be null.
Image render_light(const SceneGeometry& geo, const Camera& cam, const RenderOptions& opt,
                   RenderStats* stats = nullptr, Image* variance = nullptr);

}  // namespace radsim
