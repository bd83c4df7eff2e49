// Near and touching pairs of patches: the pairs whose factors the hemisphere
// estimator serves worst. Two patches across a room's corner exchange up to a
// fifth of their light (Howell C-14), so their factor carries the largest
// Monte Carlo variance of the row, and the chapter warns that the 1/r² kernel
// of a point-pair estimate is unstable exactly there. For these pairs radsim
// integrates Lambert's closed-form point-to-polygon factor (point_polygon.h)
// over stratified points of the smaller patch, times a visibility fraction
// that shaft culling (shaft.h) settles without rays when nothing lies between.
#pragma once
#include <cstdint>
#include <vector>

#include "solvers/geometry/scene_geometry.h"

namespace radsim {

// For every patch, the sorted list of its near partners: patches of another
// region whose box overlaps its own box grown by `reach` times its radius (or
// the other way round; the relation is symmetric), that face it, and to which
// the smaller patch's centroid sends at least `min_factor` of its light (pairs
// that exchange less carry little variance and do not need the kernel).
std::vector<std::vector<int>> find_near_pairs(const SceneGeometry& geo, double reach = 2.0,
                                              double min_factor = 0.01);

// G_ij = A_i F_ij = A_j F_ji of a near pair, integrated over `points` (at most 64) Sobol
// points of the smaller patch; `vis_rays` shadow rays per point where the
// shaft between them is not clear.
double near_pair_factor(const SceneGeometry& geo, int i, int j, int points, int vis_rays,
                        uint64_t seed, size_t* rays = nullptr);

}  // namespace radsim
