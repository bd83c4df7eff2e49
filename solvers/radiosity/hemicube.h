// The hemicube (Cohen & Greenberg 1985; the seed chapter's hemicube slides):
// the form factors of patch i by projection. A unit cube's upper half is set
// on i's centre, its five faces divided into pixels, and each pixel sees one
// patch along the ray through its centre (an item buffer; here Embree's rays
// play the z-buffer). Each pixel carries its delta form factor, exact for a
// differential area at the centre:
//   top face  (x, y, 1):        dF = dA / (pi (x^2 + y^2 + 1)^2),
//   side face (x, 1, z), z > 0: dF = z dA / (pi (x^2 + z^2 + 1)^2),
// so F_ij = sum of dF over the pixels that see j: the point-to-area factor
// from the centre of i, with the hemicube's aliasing (a patch covers whole
// pixels or none) and without the area average over i. It is radsim's
// comparison estimator (`radsim bench hemicube` against the ray-cast rows of
// form_factors.h); the solve itself never uses it.
#pragma once
#include <utility>
#include <vector>

#include "solvers/geometry/scene_geometry.h"

namespace radsim {

// Delta form factors of the pixel at (a, b) (pixel centre, cube of half-width
// 1) with area d_area: on the top face (a, b, 1) and on a side face, b the
// height above the patch's plane.
double hemicube_top_delta(double a, double b, double d_area);
double hemicube_side_delta(double a, double b, double d_area);

struct HemicubeRow {
    std::vector<std::pair<int, double>> factors;  // (patch j, F_ij), j ascending
    double back = 0;    // the share that meets the backs of one-sided surfaces
    double missed = 0;  // that leaves the scene
    size_t rays = 0;
};

// Patch i's row on a hemicube of resolution x resolution pixels on its top
// face (its sides resolution x resolution / 2), seen from the centroid.
// Panes of clear glass are seen as patches (not crossed).
HemicubeRow hemicube_row(const SceneGeometry& geo, int patch, int resolution);

}  // namespace radsim
