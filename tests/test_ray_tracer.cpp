// The Embree tracer against the brute-force reference on the same rays.
#include <gtest/gtest.h>

#include "core/sampling.h"
#include "core/scene_reader.h"
#include "solvers/geometry/scene_geometry.h"
#include "test_util.h"

using namespace radsim;

TEST(RayTracer, EmbreeAgreesWithBruteForceOnTheCornellBox) {
    Scene s = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    MeshingOptions mo;
    mo.max_patch_area = 0.01;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry fast(mesh), slow(mesh, true);
    Rng rng(7);
    int agree = 0, total = 2000, hits = 0;
    std::vector<Ray> rays;
    for (int k = 0; k < total; ++k) {
        Vec3 o(0.556 * rng.uniform(), 0.548 * rng.uniform(), 0.559 * rng.uniform() - 0.1);
        double z = 2 * rng.uniform() - 1, phi = 2 * M_PI * rng.uniform(), r = std::sqrt(1 - z * z);
        rays.push_back({o, {r * std::cos(phi), r * std::sin(phi), z}, 0, HUGE_VAL});
    }
    std::vector<Hit> batch(rays.size());
    fast.tracer().intersect_batch(rays.data(), rays.size(), batch.data());
    std::vector<uint8_t> occ(rays.size());
    fast.tracer().occluded_batch(rays.data(), rays.size(), occ.data());
    for (size_t k = 0; k < rays.size(); ++k) {
        Hit a = fast.tracer().intersect(rays[k]), b = slow.tracer().intersect(rays[k]);
        EXPECT_EQ(a.prim, batch[k].prim);
        EXPECT_EQ(bool(occ[k]), a.hit());
        EXPECT_EQ(fast.tracer().occluded(rays[k]), slow.tracer().occluded(rays[k]));
        if (a.hit()) ++hits;
        // Float vs double may pick the neighbour at a shared edge; the distance must agree.
        if (a.prim == b.prim || (a.hit() && b.hit() && std::fabs(a.t - b.t) < 1e-5)) ++agree;
    }
    EXPECT_GT(hits, total / 2);
    EXPECT_GE(agree, total - 2);
}
