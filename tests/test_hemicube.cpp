// The hemicube (solvers/radiosity/hemicube.h): its delta form factors
// integrate the hemisphere's projected solid angle, and a row converges to
// the closed-form point-to-polygon factor from the patch's centre (Howell's
// catalogue, B-2) as the pixels shrink.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/scene_reader.h"
#include "meshing/mesher.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/radiosity/hemicube.h"

namespace radsim {
namespace {

// The sum of every pixel's delta: 1 less the midpoint rule's error.
double delta_sum(int r) {
    const double d = 2.0 / r;
    double sum = 0;
    for (int i = 0; i < r; ++i)
        for (int j = 0; j < r; ++j)
            sum += hemicube_top_delta(-1 + (i + 0.5) * d, -1 + (j + 0.5) * d, d * d);
    for (int i = 0; i < r; ++i)
        for (int j = 0; j < r / 2; ++j)
            sum += 4 * hemicube_side_delta(-1 + (i + 0.5) * d, (j + 0.5) * d, d * d);
    return sum;
}

TEST(Hemicube, DeltasIntegrateTheHemisphere) {
    const double e64 = std::fabs(1 - delta_sum(64)), e256 = std::fabs(1 - delta_sum(256));
    std::printf("1 - sum of deltas: %.3g at 64 pixels, %.3g at 256\n", e64, e256);
    EXPECT_LT(e256, 1e-4);
    EXPECT_LT(e256, e64 / 8);  // second order: 16x at 4x the resolution
}

// A 0.2 m square patch on the floor and a 1 m square 1 m above, offset so
// that its edge crosses the patch's view: the row to the square against the
// closed form from the patch's centroid; and in a closed box the row sums
// to the deltas' sum, with nothing missed.
const char* kPlates = R"({"radsim": 1, "name": "plates",
  "materials": {"grey": {"reflectance": 0.5}},
  "surfaces": [
    {"polygon": [[0,0,0], [0.2,0,0], [0.2,0.2,0], [0,0.2,0]], "material": "grey"},
    {"polygon": [[0.3,-0.4,1], [0.3,0.6,1], [1.3,0.6,1], [1.3,-0.4,1]], "material": "grey"}]})";

TEST(Hemicube, ARowConvergesToThePointToPolygonFactor) {
    const Scene s = read_scene_text(kPlates, "plates.json");
    MeshingOptions mo;
    mo.max_patch_area = 1;  // each square in two triangles
    const PatchMesh m = mesh_scene(s, mo);
    const SceneGeometry geo(m);
    int floor = -1;
    for (size_t i = 0; i < m.size() && floor < 0; ++i)
        if (m.centroid[i].z < 0.5) floor = int(i);
    ASSERT_GE(floor, 0);
    const Vec3 top[4] = {{0.3, -0.4, 1}, {0.3, 0.6, 1}, {1.3, 0.6, 1}, {1.3, -0.4, 1}};
    const double exact = point_to_polygon_factor(m.centroid[size_t(floor)], {0, 0, 1}, top, 4);
    double previous = HUGE_VAL;
    for (int r : {16, 64, 256}) {
        const HemicubeRow row = hemicube_row(geo, floor, r);
        double f = 0;
        for (const auto& [j, fj] : row.factors)
            if (m.centroid[size_t(j)].z > 0.5) f += fj;
        const double err = std::fabs(f - exact) / exact;
        std::printf("resolution %d: F %.6f against %.6f (%.3f%%), missed %.4f, %zu rays\n", r, f,
                    exact, 100 * err, row.missed, row.rays);
        EXPECT_LT(err, previous);
        EXPECT_NEAR(f + row.missed + row.back, delta_sum(r), 1e-12);
        previous = err;
    }
    EXPECT_LT(previous, 5e-3);
}

TEST(Hemicube, AClosedBoxsRowIsWhole) {
    const Scene s = read_scene_text(R"({"radsim": 1, "name": "box",
      "materials": {"grey": {"reflectance": 0.5}},
      "surfaces": [{"box": {"min": [0,0,0], "max": [2,1,1]}, "material": "grey", "faces": "inward"}]})",
                                    "box.json");
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    const PatchMesh m = mesh_scene(s, mo);
    const SceneGeometry geo(m);
    for (int i : {0, int(m.size() / 2), int(m.size()) - 1}) {
        const HemicubeRow row = hemicube_row(geo, i, 64);
        double sum = 0;
        for (const auto& [j, f] : row.factors) {
            EXPECT_NE(j, i);  // a planar patch does not see itself
            sum += f;
        }
        EXPECT_EQ(row.missed, 0);
        EXPECT_EQ(row.back, 0);
        EXPECT_NEAR(sum, delta_sum(64), 1e-12) << "patch " << i;
    }
}

}  // namespace
}  // namespace radsim
