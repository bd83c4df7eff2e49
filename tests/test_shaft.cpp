// Shaft culling (solvers/shaft.h): the shaft holds every segment between its
// two boxes, cuts away what lies outside their convex hull, and skipping
// shadow rays where nothing enters it changes no answer, only the ray count.
#include <gtest/gtest.h>

#include <random>

#include "solvers/geometry/shaft.h"
#include "solvers/radiosity/form_factors.h"
#include "solvers/sensors/sensors.h"
#include "test_util.h"

using namespace radsim;

namespace {

Box3 box(Vec3 lo, Vec3 hi) {
    Box3 b;
    b.extend(lo);
    b.extend(hi);
    return b;
}

}  // namespace

TEST(Shaft, ContainsEverySegmentBetweenItsBoxes) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    auto random_box = [&](int flat) {
        Vec3 a(4 * u(rng), 4 * u(rng), 4 * u(rng)), b = a + Vec3(u(rng), u(rng), u(rng));
        if (flat >= 0) b[flat] = a[flat];  // a patch in an axis plane
        return box(a, b);
    };
    int planes = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        Box3 a = random_box(trial % 4 - 1), b = random_box(trial % 3 - 1);
        if (trial % 7 == 0) b = box(b.lo, b.lo);  // a sensor point
        Shaft s(a, b);
        planes += s.plane_count();
        for (int k = 0; k < 20; ++k) {
            Vec3 p(a.lo.x + u(rng) * (a.hi.x - a.lo.x), a.lo.y + u(rng) * (a.hi.y - a.lo.y),
                   a.lo.z + u(rng) * (a.hi.z - a.lo.z));
            Vec3 q(b.lo.x + u(rng) * (b.hi.x - b.lo.x), b.lo.y + u(rng) * (b.hi.y - b.lo.y),
                   b.lo.z + u(rng) * (b.hi.z - b.lo.z));
            Vec3 x = p + (q - p) * u(rng);
            ASSERT_TRUE(s.may_enter(x, x, x, 0)) << "trial " << trial;
            ASSERT_TRUE(s.may_overlap(box(x, x), 0)) << "trial " << trial;
        }
    }
    EXPECT_GT(planes, 2000);  // the connecting planes exist, not just the union box
}

TEST(Shaft, CutsAwayWhatLiesOutsideTheHull) {
    // A = [0,1]^3, B = [2,3] x [0,1] x [2,3]: in the x-z projection the hull's
    // upper-left edge runs from (0, 1) to (2, 3), z = x + 1.
    Shaft s(box({0, 0, 0}, {1, 1, 1}), box({2, 0, 2}, {3, 1, 3}));
    auto in = [&](Vec3 x) { return s.may_enter(x, x, x, 0); };
    EXPECT_TRUE(in({1.5, 0.5, 1.5}));
    EXPECT_TRUE(in({0.5, 0.5, 1.45}));
    EXPECT_FALSE(in({0.5, 0.5, 1.55}));  // inside the union box, beyond z = x + 1
    EXPECT_FALSE(in({0.1, 0.5, 2.9}));
    EXPECT_FALSE(in({2.9, 0.5, 0.1}));
    EXPECT_FALSE(in({1.5, 1.5, 1.5}));  // outside the union box
    // A triangle that straddles the hull enters, one beyond a face does not,
    // nor one touching a face within the tolerance.
    EXPECT_TRUE(s.may_enter({0.5, 0.5, 2.5}, {2.5, 0.5, 0.5}, {2.5, 0.6, 0.5}, 0));
    EXPECT_FALSE(s.may_enter({0, 1.0 + 1e-9, 0}, {3, 1.0 + 1e-9, 0}, {0, 1.0, 3}, 1e-6));
}

namespace {

// A 4 x 4 x 3 m room, a 1 x 1 m lamp in the ceiling and a table of 1.2 x 0.8 m
// at 0.75 m: points under the table are in its shadow, most others see the lamp freely.
Scene room_with_table() {
    Scene s;
    int wall = test::grey(s, "wall", 0.5), lamp = test::grey(s, "lamp", 0.0, 100.0),
        wood = test::grey(s, "wood", 0.4);
    s.add_box({0, 0, 0}, {4, 4, 3}, wall, true, "room");
    s.add_polygon(test::rect_z(1.5, 1.5, 2.5, 2.5, 2.999, false, lamp));
    s.add_polygon(test::rect_z(1.4, 0.6, 2.6, 1.4, 0.75, true, wood));
    s.add_polygon(test::rect_z(1.4, 0.6, 2.6, 1.4, 0.73, false, wood));
    return s;
}

}  // namespace

TEST(Shaft, SkippedShadowRaysChangeNoAnswer) {
    Scene s = room_with_table();
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    ASSERT_FALSE(geo.convex());
    // The shaft from under the table to the lamp holds the table; the one from the open floor does
    // not.
    Box3 lamp = box({1.5, 1.5, 2.999}, {2.5, 2.5, 2.999});
    auto point = [&](Vec3 p) { return box(p, p); };
    EXPECT_FALSE(geo.shaft_clear(point({2, 1, 0.01}), lamp, -1, -1));
    EXPECT_TRUE(geo.shaft_clear(point({2, 3, 0.01}), lamp, -1, -1));
    // A sensor on the floor (its own surface touches the shaft) and one on the table top.
    EXPECT_TRUE(geo.shaft_clear(point({2, 3, 0}), lamp, -1, -1));
    EXPECT_TRUE(geo.shaft_clear(point({2, 1, 0.75 + geo.epsilon()}), lamp, -1, -1));

    // Sensors on a grid over the floor, in and out of the table's shadow.
    SensorSet set;
    set.name = "floor";
    for (double x = 0.25; x < 4; x += 0.5)
        for (double y = 0.25; y < 4; y += 0.5) set.points.push_back({{x, y, 0.0}, {0, 0, 1}});
    SensorOptions on, off;
    off.shaft_culling = false;
    // A fixed number of shadow rays a patch in the penumbrae (no target),
    // so that their rays, alike in both, do not dilute what the shafts save.
    on.gather_rel_error = off.gather_rel_error = 0;
    size_t rays_on = 0, rays_off = 0;
    auto a = compute_sensors(geo, {set}, {}, on, &rays_on);
    auto b = compute_sensors(geo, {set}, {}, off, &rays_off);
    int shadowed = 0;
    for (size_t k = 0; k < set.points.size(); ++k) {
        EXPECT_DOUBLE_EQ(a[0][k].total().g, b[0][k].total().g) << "point " << k;
        shadowed += a[0][k].total().g < 1e-9;
    }
    EXPECT_GT(shadowed, 0);
    EXPECT_LT(rays_on,
              rays_off * 3 / 4);  // 64 shadow rays saved at each point that sees the lamp freely

    // The form factors: the same matrix, fewer rays.
    FormFactorOptions fon, foff;
    fon.rays_per_patch = foff.rays_per_patch = 256;
    foff.shaft_culling = false;
    FormFactors f1 = compute_form_factors(geo, fon), f2 = compute_form_factors(geo, foff);
    ASSERT_EQ(f1.G.nonZeros(), f2.G.nonZeros());
    EXPECT_EQ((Eigen::SparseMatrix<float, Eigen::RowMajor, int>(f1.G - f2.G))
                  .coeffs()
                  .cwiseAbs()
                  .maxCoeff(),
              0.0f);
    EXPECT_GT(f1.shafts_clear, f1.shafts_tested / 2);
    EXPECT_LT(f1.shafts_clear, f1.shafts_tested);  // the patches under the table still cast rays
    EXPECT_LT(f1.rays, f2.rays);
}

TEST(Shaft, WallsCertainlyBlockOnlyWhatTheyBlock) {
    // A 2 m square wall in z = 0 and, of another material (another region), a
    // wall of the same size with a 1 m window in its middle.
    Scene s;
    int wall = test::grey(s, "wall", 0.5), other = test::grey(s, "other", 0.5);
    s.add_polygon(test::rect_z(-1, -1, 1, 1, 0, true, wall));
    for (const InputPolygon& p :
         {test::rect_z(5, -1, 7, -0.5, 0, true, other), test::rect_z(5, 0.5, 7, 1, 0, true, other),
          test::rect_z(5, -0.5, 5.5, 0.5, 0, true, other),
          test::rect_z(6.5, -0.5, 7, 0.5, 0, true, other)})
        s.add_polygon(p);
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    const int solid = mesh.region[0];
    int framed = -1;
    for (size_t i = 0; i < mesh.size(); ++i)
        if (mesh.centroid[i].x > 3) framed = mesh.region[i];
    ASSERT_GE(framed, 0);
    EXPECT_EQ(mesh.region_rings[size_t(solid)].size(), 1u);
    EXPECT_EQ(mesh.region_rings[size_t(framed)].size(), 2u);  // the frame and its window

    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    auto random_box = [&](double x0, double z0, double z1, double size) {
        Vec3 a(x0 + 3 * u(rng) - 1.5, 3 * u(rng) - 1.5, z0 + (z1 - z0) * u(rng));
        return box(a, a + Vec3(size * u(rng), size * u(rng), 0.3 * u(rng)));
    };
    auto point_in = [&](const Box3& b) {
        return Vec3(b.lo.x + u(rng) * (b.hi.x - b.lo.x), b.lo.y + u(rng) * (b.hi.y - b.lo.y),
                    b.lo.z + u(rng) * (b.hi.z - b.lo.z));
    };
    int blocked[2] = {0, 0};
    for (int trial = 0; trial < 4000; ++trial) {
        const int w = trial % 2;  // 0: the solid wall, 1: the framed one
        const double cx = w ? 6 : 0, size = w ? 0.15 : 0.6;
        Box3 a = random_box(cx, 0.05, 2, size), b = random_box(cx, -2, -0.35, size);
        if (trial % 4 >= 2) std::swap(a, b);
        if (!geo.blocks_shaft(w ? framed : solid, a, b)) continue;
        ++blocked[w];
        // Every segment between the boxes crosses z = 0 on the wall, not in the window.
        for (int k = 0; k < 50; ++k) {
            Vec3 p = point_in(a), q = point_in(b);
            Vec3 x = p + (q - p) * (p.z / (p.z - q.z));
            ASSERT_LT(std::fabs(x.x - cx), 1.0) << "trial " << trial;
            ASSERT_LT(std::fabs(x.y), 1.0) << "trial " << trial;
            if (w) {
                ASSERT_FALSE(std::fabs(x.x - cx) < 0.5 && std::fabs(x.y) < 0.5)
                    << "through the window, trial " << trial;
            }
        }
    }
    EXPECT_GT(blocked[0], 100);  // not vacuous
    EXPECT_GT(blocked[1], 50);
    // Boxes on one side, one touching the plane, or a segment through the window: never blocked.
    EXPECT_FALSE(geo.blocks_shaft(solid, box({0, 0, 0.5}, {0.1, 0.1, 0.6}),
                                  box({0, 0, 1}, {0.1, 0.1, 1.1})));
    EXPECT_FALSE(geo.blocks_shaft(solid, box({0, 0, 0}, {0.1, 0.1, 0.6}),
                                  box({0, 0, -1}, {0.1, 0.1, -0.9})));
    EXPECT_FALSE(geo.blocks_shaft(framed, box({5.9, 0, 1}, {6, 0.1, 1.1}),
                                  box({6, 0, -1}, {6.1, 0.1, -0.9})));
    EXPECT_TRUE(geo.blocks_shaft(framed, box({5.2, 0, 1}, {5.3, 0.1, 1.1}),
                                 box({5.2, 0, -1}, {5.3, 0.1, -0.9})));
}

TEST(Shaft, LampBehindAWallCostsOneRay) {
    // Two rooms side by side, 0.2 m apart; the lamp lights room A only. Every
    // receiver of room B has the two solid walls between it and the lamp.
    Scene s;
    int wall = test::grey(s, "wall", 0.5), lamp = test::grey(s, "lamp", 0.0, 100.0);
    s.add_box({0, 0, 0}, {2, 2, 2}, wall, true, "room A");
    s.add_box({2.2, 0, 0}, {4.2, 2, 2}, wall, true, "room B");
    s.add_polygon(test::rect_z(0.8, 0.8, 1.2, 1.2, 1.999, false, lamp));
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions on, off;
    on.rays_per_patch = off.rays_per_patch = 64;
    off.shaft_culling = false;
    FormFactors f1 = compute_form_factors(geo, on), f2 = compute_form_factors(geo, off);
    ASSERT_EQ(f1.G.nonZeros(), f2.G.nonZeros());
    EXPECT_EQ((Eigen::SparseMatrix<float, Eigen::RowMajor, int>(f1.G - f2.G))
                  .coeffs()
                  .cwiseAbs()
                  .maxCoeff(),
              0.0f);
    size_t in_b = 0;
    for (size_t i = 0; i < mesh.size(); ++i) in_b += mesh.centroid[i].x > 2.1;
    EXPECT_GT(f1.shafts_blocked, in_b / 2) << "of " << f1.shafts_tested << " shafts tested";
    EXPECT_LT(f1.rays, f2.rays);
}
