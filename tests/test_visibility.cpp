// The visible fraction of an emitting surface from a point
// (solvers/geometry/visibility.h) against an exact answer: a square lamp
// whose half is hidden by a blocker edge right above the point is half
// visible, by symmetry of the kernel cos cos / r^4 about the edge's plane.
#include <gtest/gtest.h>

#include <memory>

#include "meshing/mesher.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/geometry/visibility.h"
#include "test_util.h"

namespace radsim {
namespace {

TEST(Visibility, HalfHiddenLampIsHalfVisibleForEverySeed) {
    Scene s;
    const int lamp = test::grey(s, "lamp", 0.0, 10.0), block = test::grey(s, "block", 0.5);
    s.add_polygon(test::rect_z(0, 0, 1, 1, 1, false, lamp));
    // The blocker's edge x = 0.5 at height 0.5, above the point (0.5, 0.5, 0):
    // it hides exactly the lamp's half x < 0.5 from it.
    s.add_polygon(test::rect_z(-1, -1, 0.5, 2, 0.5, false, block));
    MeshingOptions mo;
    mo.max_patch_area = 1.0;  // the lamp: two triangles across the shadow line
    const PatchMesh mesh = mesh_scene(s, mo);
    const SceneGeometry geo(mesh);
    std::vector<int> patches;
    std::vector<double> cdf;
    double area = 0;
    int region = -1;
    for (size_t p = 0; p < mesh.size(); ++p)
        if (mesh.material[p] == lamp) {
            patches.push_back(int(p));
            area += mesh.area[p];
            cdf.push_back(area);
            region = mesh.region[p];
        }
    ASSERT_GE(patches.size(), 2u);
    for (double& c : cdf) c /= area;
    const EmitterSurface surface{patches, cdf, region};
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        bool agree = true;
        const double v =
            surface_visible_fraction(geo, surface, {0.5, 0.5, 0}, {0, 0, 1}, seed, 4096, agree);
        EXPECT_NEAR(v, 0.5, 0.01) << "seed " << seed;
        EXPECT_FALSE(agree);
    }
}

}  // namespace
}  // namespace radsim
