// Randomised quasi-Monte Carlo in the direct light: over the seeds, every
// sample point must be uniformly distributed over what it samples (Owen 1997;
// Kollig & Keller 2002), or the estimates are biased and the seed-to-seed
// spread understates their error. Each test draws one point per seed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/sampling.h"
#include "meshing/mesher.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/geometry/visibility.h"
#include "solvers/lights/direct_light.h"
#include "test_util.h"

namespace radsim {
namespace {

using test::grey;

int first_emitter(const PatchMesh& m) {
    for (size_t i = 0; i < m.size(); ++i)
        if (!m.exitance[i].is_zero()) return int(i);
    return -1;
}

// Points of an emitting triangle seen from the origin, the part with x < 0
// hidden behind a plate: with one shadow ray per call, the mean over seeds of
// the visible fraction is the visible share of the triangle's area. The
// triangle (-1,0), (1,-1), (1,1) at z = 1 has 3/4 of its area at x > 0 and
// its edges 1/2 or 1: a sample confined to one edge for small k (a scramble
// that leaves top bits of a dimension unscrambled) reads 1/2 or 1.
TEST(RandomStreams, OneShadowRayIsUnbiasedOverSeeds) {
    Scene s;
    int lamp = grey(s, "lamp", 0, 10), plate = grey(s, "plate", 0.5);
    InputPolygon tri;
    tri.vertices = {{-1, 0, 1}, {1, 1, 1}, {1, -1, 1}};  // facing down
    tri.material = lamp;
    tri.origin = "lamp";
    s.add_polygon(tri);
    s.add_polygon(test::rect_z(-10, -10, 0, 10, 0.5, false, plate));
    MeshingOptions mo;
    mo.max_patch_area = 4;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    const int e = first_emitter(mesh);
    ASSERT_GE(e, 0);
    int lamp_patches = 0;
    for (size_t i = 0; i < mesh.size(); ++i) lamp_patches += !mesh.exitance[i].is_zero();
    ASSERT_EQ(lamp_patches, 1);
    const int n = 4000;
    double sum = 0;
    for (int seed = 0; seed < n; ++seed)
        sum += visible_fraction(geo, Vec3(0, 0, 0), Vec3(0, 0, 1), e, 1,
                                stream_key(uint64_t(seed), Stream::SensorPoint));
    const double mean = sum / n, sigma = std::sqrt(0.75 * 0.25 / n);
    EXPECT_NEAR(mean, 0.75, 4 * sigma);
}

// Cell of a point with barycentrics (l1, l2) in the triangle cut into 16 equal
// triangles (4 per side): 10 upright, 6 inverted.
int cell16(double l1, double l2) {
    const double a = 4 * l1, b = 4 * l2;
    int i = std::min(3, int(std::floor(a))), j = std::min(3, int(std::floor(b)));
    const bool up = (a - i) + (b - j) < 1 || i + j == 3;
    return (i * 4 + j) * 2 + (up ? 0 : 1);
}

// The direct pass's receiver points: one point per seed on a floor patch
// under a lamp must cover the patch uniformly over the seeds (chi-square over
// 16 equal cells, 15 degrees of freedom, 99.9% point 37.7). A dimension
// scrambled without the seed puts every seed's point on two segments.
TEST(RandomStreams, ReceiverPointsCoverThePatchOverSeeds) {
    Scene s;
    int lamp = grey(s, "lamp", 0, 10), floor = grey(s, "floor", 0.5);
    InputPolygon tri;
    tri.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};  // facing up
    tri.material = floor;
    tri.origin = "floor";
    s.add_polygon(tri);
    s.add_polygon(test::rect_z(0, 0, 1, 1, 1, false, lamp));
    MeshingOptions mo;
    mo.max_patch_area = 4;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    int r = -1;
    for (size_t i = 0; i < mesh.size(); ++i)
        if (mesh.exitance[i].is_zero()) r = int(i);
    ASSERT_GE(r, 0);
    const Vec3 a = mesh.vertex(uint32_t(r), 0), b = mesh.vertex(uint32_t(r), 1),
               c = mesh.vertex(uint32_t(r), 2);
    const DirectLight lights(geo);
    DirectLight::Scratch scratch = lights.make_scratch();
    const int n = 3200;
    std::vector<int> count(32, 0);
    for (int seed = 0; seed < n; ++seed) {
        lights.patch_factors(r, 1, uint64_t(seed), 1, scratch);
        for (int t : scratch.touched) scratch.sum[size_t(t)] = 0;
        scratch.touched.clear();
        ASSERT_EQ(scratch.points.size(), 1u);
        // Barycentrics of the point in the floor's plane (z = 0; the offset is along z).
        const Vec3 p = scratch.points[0];
        const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        const double l1 = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / det;
        const double l2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / det;
        ++count[size_t(cell16(std::clamp(l1, 0.0, 1.0), std::clamp(l2, 0.0, 1.0)))];
    }
    double chi2 = 0;
    int cells = 0;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; i + j < 4; ++j)
            for (int up = 0; up < (i + j == 3 ? 1 : 2); ++up) {
                const double expect = n / 16.0, d = count[size_t((i * 4 + j) * 2 + up)] - expect;
                chi2 += d * d / expect;
                ++cells;
            }
    ASSERT_EQ(cells, 16);
    EXPECT_LT(chi2, 37.7);
}

}  // namespace
}  // namespace radsim
