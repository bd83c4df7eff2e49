// The sky's first shot into the patches (issue 18, daylight; core/sky.h):
// each patch's mean irradiance from the sky and the ground beyond the model,
//     H_sky = integral over the hemisphere of L_sky(w) V(x, w) cos dw,
// estimated with cosine-distributed rays from stratified points over the
// patch, H = pi mean(L_sky over the rays that leave the scene), V being 0
// where a ray meets the model. A probe of as many rays decides the
// estimate's own: 16 times as many where a patch sees the sky over only part
// of its hemisphere (through a window). The sun's beam, where the sky has one, adds E_dn cos times
// the share of stratified points that see the sun (shadow rays; clear glass passes its
// transmittance). The light it finds is what the sky puts into the scene: the energy balance's
// emitted power (LuminaireShot: front, back, nothing escaped).
#pragma once
#include <cstdint>
#include <vector>

#include "core/sky.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/lights/point_lights.h"

namespace radsim {

LuminaireShot sky_first_shot(const SceneGeometry& geo, const Sky& sky, uint64_t seed,
                             int first_rays = 64);

// The keys that seed one triangle's estimate: its points, its directions, its sun's points.
struct SkyKeys {
    uint64_t points, directions, beam;
};
// The sky's and the sun's mean irradiance over the triangle `tri` (patch
// `patch`, or a part of it, with the patch's normal) on side `side` (0: the
// front, 1: the back), as the first shot takes it per patch: W/m², what of
// it crossed clear glass and what of it is the sun's beam (grey), and the
// sky's part's standard error (grey, from the rays' spread). `rays` and
// `hits` are scratch space; `ray_count` counts the rays.
struct SkyOnTriangle {
    Rgb irradiance;
    double through = 0, sun = 0, sigma = 0;
};
SkyOnTriangle sky_on_triangle(const SceneGeometry& geo, const Sky& sky, const Vec3 tri[3],
                              int patch, int side, const SkyKeys& keys, int first_rays,
                              size_t& ray_count, std::vector<Ray>& rays, std::vector<Hit>& hits);

// The sun's beam at a point of unit normal n whose shadow ray leaves from
// `from`: E_dn max(0, n . s) times what gets through (0 in shadow, clear
// glass its transmittance), W/m²; 0 without a beam. `rays` counts the ray.
Rgb beam_at(const SceneGeometry& geo, const Sky& sky, const Vec3& n, const Vec3& from,
            size_t* rays);

// Adds `b` (another source's shot) to `a`.
void add_shot(LuminaireShot& a, const LuminaireShot& b);

}  // namespace radsim
