// The length scale over which a scene's surfaces exchange light.
#pragma once

#include <cstdint>

#include "solvers/geometry/scene_geometry.h"

namespace radsim {

// The mean distance a cosine-distributed ray leaving the surfaces travels
// before it meets one: the mean chord length, 4V/S in a closed convex room
// (Cauchy's formula; 2.4 m in a 4 x 4 x 3 m room), the same for one room as
// for a building of a thousand. Points by area over the patches of `geo`,
// stratified, `rays` in all; rays that leave the scene do not count. 0 when
// none hits.
double mean_free_path(const SceneGeometry& geo, int rays, uint64_t seed);

}  // namespace radsim
