// Images from a radiosity solution.
//
// Per-pixel gather (the "final gather" of Reichert 1992 / Lischinski et al.
// 1993, Cohen & Wallace §9.3): at the first hit x, seen from the camera,
//   L(x) = L_e(x) + rho/pi E_direct(x) + rho/pi ∫ (B_j - M_j)/pi cos dω,
// with the direct term from the emitters sampled with shadow rays (the same
// light sampler as the path tracer) and the indirect term from one
// cosine-distributed ray per sample into the solution. The gather hit's own
// emission M_j is left out because the direct term counted it; so the
// piecewise-constant solution's blockiness is blurred by one bounce and the
// shadows are sharp.
//
// Preview (per_pixel_gather = false): L = B(x)/pi with B interpolated
// linearly across each patch from vertex values, each the area-weighted mean
// of the B of the patches around the vertex (smooth, Gouraud-style; no rays
// beyond the camera's).
#pragma once
#include <vector>

#include "core/image.h"
#include "core/scene.h"
#include "core/vec.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/views/path_tracer.h"

namespace radsim {

// `radiosity` is B per patch of geo.mesh() (W/m²). Throws std::invalid_argument
// when its size does not match the mesh. `variance` as for render_path.
Image render_gather(const SceneGeometry& geo, const Camera& cam, const std::vector<Rgb>& radiosity,
                    const RenderOptions& opt, bool per_pixel_gather = true,
                    RenderStats* stats = nullptr, Image* variance = nullptr);

// Per-vertex radiosity for the preview: area-weighted mean over adjacent patches.
std::vector<Rgb> vertex_radiosity(const PatchMesh& mesh, const std::vector<Rgb>& radiosity);

}  // namespace radsim
