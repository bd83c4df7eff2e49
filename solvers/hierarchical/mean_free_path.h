// The length scale over which a scene's surfaces exchange light.
#pragma once

#include <cstdint>
#include <vector>

#include "core/luminaire.h"
#include "solvers/geometry/scene_geometry.h"

namespace radsim {

// The mean distance a cosine-distributed ray leaving the surfaces travels
// before it meets one: the mean chord length, 4V/S in a closed convex room
// (Cauchy's formula; 2.4 m in a 4 x 4 x 3 m room), the same for one room as
// for a building of a thousand. Points by area over the patches of `geo`,
// stratified, `rays` in all; rays that leave the scene do not count. 0 when
// none hits.
double mean_free_path(const SceneGeometry& geo, int rays, uint64_t seed);

// The same length measured where the light goes: the mean length of the
// segments between surfaces of light paths (`rays` rays in all), walked from
// the emitting patches of `geo` (cosine-distributed from their emitting
// side, by power) and from the luminaires (uniform directions weighted by
// their intensity), each continued from the side of the surface it meets,
// kLightPathSegments bounces at most; a walk ends where it leaves the scene
// or meets the back of a one-sided surface. The first segment, from the
// source, does not count. The two kinds of source share by their flux. It
// counts no ray inside a closed solid or out of a face pressed against
// another, which light never travels but which a model of solids with
// two-sided faces (an IFC export) is full of: in a 4 x 4 x 3 m room of
// 0.2 m walls and slabs, mean_free_path reads 0.92 m, this 2.0 m. 0 when the
// walks met fewer than 256 surfaces (no source, or light that escapes).
constexpr int kLightPathSegments = 4;
double light_free_path(const SceneGeometry& geo, const std::vector<Luminaire>& luminaires, int rays,
                       uint64_t seed);

}  // namespace radsim
