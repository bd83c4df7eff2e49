// Bidirectional path tracing (Veach & Guibas 1994, 1995; Lafortune &
// Willems 1993; Veach 1997, ch. 10; pbrt-v3 §16.3): for every camera sample
// a camera subpath and a light subpath (from the emitting patches and the
// luminaires, emission_sampler.h) are traced, and every prefix of one is
// joined to every prefix of the other, so that a path of n vertices is
// estimated by each of its strategies (s light vertices, t camera
// vertices, s + t = n): s = 0 the camera path finds an emitter (the path
// tracer without light sampling), s = 1 next-event estimation, t = 1 the
// light path joined to the camera (light tracing, splatted into whichever
// pixel it lands in), and all between. Each is weighted by the power
// heuristic over the densities of all strategies that could have made the
// same path (Veach Eq. 10.9, beta = 2), computed from the vertices' area
// densities p^->_i and p^<-_i; the weights of a path's strategies sum to
// one, so the sum is unbiased. Russian roulette and the choice at a pane
// of clear glass (pass with tau / (tau + rho), as render_path does) are
// left out of the weights' densities: the weights still sum to one, and
// each strategy's own contribution divides by its true density.
// Surfaces are Lambertian; a luminaire is a point of its opening that no
// camera path can hit (s = 0 and the luminaire joined to the camera have
// weight zero). The sky is not a source here (render refuses it).
//
// A pixel's value is the mean of its own samples' t >= 2 strategies plus
// every sample's splats into it over all samples (pbrt's "splatScale").
// Samples are traced in blocks of pixels whose splats are added in block
// order: the image is the same for any thread count.
#pragma once
#include "core/image.h"
#include "core/scene.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/views/path_tracer.h"

namespace radsim {

// The bidirectional radiance image, W/(m²·sr) per channel; `variance` as
// render_path gives it (the pixel's own samples' variance plus the splats'
// from their per-sample totals); stats->mean_variance the image mean's.
Image render_bidirectional(const SceneGeometry& geo, const Camera& cam, const RenderOptions& opt,
                           RenderStats* stats = nullptr, Image* variance = nullptr);

}  // namespace radsim
