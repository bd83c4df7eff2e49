// The visible fraction of an emitting surface from a point
// (solvers/geometry/visibility.h) against an exact answer: a square lamp
// whose half is hidden by a blocker edge right above the point is half
// visible, by symmetry of the kernel cos cos / r^4 about the edge's plane.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/sampling.h"
#include "meshing/mesher.h"
#include "solvers/geometry/point_polygon.h"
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

// VisibilityReplicates measures its own error: behind an oblique blocker
// edge (no symmetry, the shadow line across both of the lamp's triangles),
// the visible factor sum_e F_e V_e of 400 independently seeded estimates at
// 1024 rays against the closed form of the lit part of the lamp, which the
// edge's projection from the point cuts off. With 8 copies the error over
// the copies' standard error is Student's t with 7 degrees of freedom: its
// mean square is 7/5 (+-0.14 over 400 runs) and |t| > 7 has probability
// 2e-4 a run.
TEST(Visibility, ReplicatesMeasureTheirOwnErrorBehindAnObliqueEdge) {
    Scene s;
    const int lamp = test::oblique_edge_scene(s);
    MeshingOptions mo;
    mo.max_patch_area = 1.0;
    const PatchMesh mesh = mesh_scene(s, mo);
    const SceneGeometry geo(mesh);
    const Vec3 p{0.5, 0.5, 0}, n{0, 0, 1};
    const std::array<Vec3, 4> lit = test::oblique_edge_lit();
    const double exact = point_to_polygon_factor(p, n, lit.data(), 4);
    std::vector<int> tris;
    std::vector<double> f;
    double whole = 0;
    for (size_t e = 0; e < mesh.size(); ++e)
        if (mesh.material[e] == lamp) {
            const Vec3 t[3] = {mesh.vertex(uint32_t(e), 0), mesh.vertex(uint32_t(e), 1),
                               mesh.vertex(uint32_t(e), 2)};
            tris.push_back(int(e));
            f.push_back(point_to_polygon_factor(p, n, t, 3));
            whole += f.back();
        }
    ASSERT_GE(tris.size(), 2u);
    ASSERT_GT(exact, 0.3 * whole);
    ASSERT_LT(exact, 0.8 * whole);
    const int runs = 400;
    double z2 = 0, zmax = 0, err = 0;
    for (int run = 0; run < runs; ++run) {
        double est = 0, var = 0;
        for (size_t q = 0; q < tris.size(); ++q) {
            VisibilityReplicates r(geo, p, n, tris[q], derive_key(uint64_t(run), q));
            r.extend(1024);
            ASSERT_EQ(r.rays(), 1024);
            est += f[q] * r.mean();
            var += f[q] * f[q] * r.std_error() * r.std_error();
        }
        ASSERT_GT(var, 0);
        const double z = (est - exact) / std::sqrt(var);
        z2 += z * z / runs;
        zmax = std::max(zmax, std::fabs(z));
        err += std::fabs(est - exact) / exact / runs;
    }
    std::printf("[ replicas ] mean z^2 %.3f, largest |z| %.2f, mean |error| %.3f%%\n", z2, zmax,
                100 * err);
    EXPECT_GT(z2, 1.0);
    EXPECT_LT(z2, 1.9);
    EXPECT_LT(zmax, 7.0);
    EXPECT_LT(err, 0.01);  // and the estimate is a good one: 1024 rays within 1% on average
}

}  // namespace
}  // namespace radsim
