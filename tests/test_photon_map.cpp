// Photon mapping with a final gather (solvers/views/photon_mapper.h,
// photon_map.h). The estimate is consistent, not unbiased: its error must
// fall as the photons grow, towards the exact answer of the white furnace
// and towards the path tracer's image of the Cornell box; and it must be
// the same image for any thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>

#include "core/photometry.h"
#include "core/scene_reader.h"
#include "meshing/mesher.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/views/path_tracer.h"
#include "solvers/views/photon_map.h"
#include "solvers/views/photon_mapper.h"
#include "test_util.h"
#include "view_scenes.h"

using namespace radsim;

namespace {

using Meshed = test::MeshedScene;

double mean_g(const Image& img) {
    double m = 0;
    for (const Rgb& p : img.pixels) m += p.g / double(img.pixels.size());
    return m;
}

}  // namespace

// The image mean's error against a reference at 4x, 16x the photons: the
// map's bias is its blur at the surfaces' edges (a disc cut by an edge holds
// fewer photons than its area says), proportional to the radius, so it
// halves with each 4x (measured on the Cornell box: -1.15%, -0.61%,
// -0.26%, -0.05% from 15,625 to 1M photons; the furnace: -1.50%, -0.77%,
// -0.38% to 250,000); the test asks for a fall by a third at each step and
// the largest map within 0.5%. Without the k-th photon left out (photon_map.h)
// the Cornell box read +0.39% at 1M photons and rising.
void expect_converging(const Meshed& s, const Camera& cam, double reference, double ref_sd) {
    double last = HUGE_VAL;
    for (const size_t photons : {15625, 62500, 250000}) {
        RenderOptions o;
        o.spp = 128;
        o.photons = photons;
        o.seed = 6;
        RenderStats st;
        Image var;
        const Image img = render_photon(*s.geo, cam, o, &st, &var);
        ASSERT_EQ(st.invalid_samples, 0u);
        double v = 0;  // the gather's noise of the mean (the map's is the bias asked about)
        for (const Rgb& x : var.pixels) v += x.g / o.spp;
        const double sd = std::sqrt(v) / double(img.pixels.size());
        const double err = mean_g(img) / reference - 1;
        std::printf(
            "[ photons  ] %s, %zu photons: mean %.5f, reference %.5f: %+.2f%% (noise "
            "%.2f%%), %.2f s\n",
            s.scene.name.c_str(), photons, mean_g(img), reference, 100 * err,
            100 * std::hypot(sd, ref_sd) / reference, st.seconds);
        // The gather's seed is the same at every count, and the reference
        // the same: their noise (a per-sample bound, overstated by the
        // stratified samples) is common to the three, and the falls are the map's.
        EXPECT_LT(std::fabs(err), 2.0 / 3 * last) << photons << " photons";
        last = std::fabs(err);
    }
    EXPECT_LT(last, 0.005);
}

// The white furnace: every pixel L_e / (1 - rho), exactly.
TEST(PhotonMap, TheFurnaceConvergesToItsExactRadiance) {
    const Meshed s(test::furnace_scene(0.8, 1.0), 0.1);
    expect_converging(s, test::furnace_camera(32, 24), 1.0 / (1 - 0.8), 0.0);
}

// The Cornell box against the path tracer at 1024 spp.
TEST(PhotonMap, TheCornellBoxConvergesToThePathTracersImage) {
    Scene scene = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    Camera cam = scene.cameras[0];
    cam.width = 48;
    cam.height = 48;
    const Meshed s(std::move(scene), 0.002);
    RenderOptions po;
    po.spp = 1024;
    po.seed = 5;
    Image pv;
    const Image path = render_path(*s.geo, cam, po, nullptr, &pv);
    double v = 0;
    for (const Rgb& x : pv.pixels) v += x.g / po.spp;
    expect_converging(s, cam, mean_g(path), std::sqrt(v) / double(path.pixels.size()));
}

// The map's photons are kept in the order of their paths' blocks, so the
// map, and the image, are the same for any thread count.
TEST(PhotonMap, SameSeedSameImageForAnyThreadCount) {
    Scene scene = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    Camera cam = scene.cameras[0];
    cam.width = 24;
    cam.height = 24;
    const Meshed s(std::move(scene), 0.01);
    RenderOptions o;
    o.spp = 4;
    o.photons = 20000;
    Image a;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = render_photon(*s.geo, cam, o);
    }
    const Image b = render_photon(*s.geo, cam, o);
    for (size_t i = 0; i < a.pixels.size(); ++i) ASSERT_EQ(a.pixels[i].g, b.pixels[i].g) << i;
}

// The density estimate of an even field of photons on a plane is its
// irradiance (the k-th photon, on the disc's edge, left out); photons on a
// face turned away are not counted.
TEST(PhotonMap, AnEvenFieldReadsItsIrradiance) {
    std::vector<Photon> photons;
    Rng rng(3, 1);
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        photons.push_back({{rng.uniform(), rng.uniform(), 0}, {0, 0, 1}, Rgb(1.0 / n)});
        // The other face of the same plane, under it: light that must not leak.
        photons.push_back({{rng.uniform(), rng.uniform(), -1e-4}, {0, 0, -1}, Rgb(5.0 / n)});
    }
    const PhotonMap map(std::move(photons), 50);
    double sum = 0;
    const int queries = 2000;
    for (int q = 0; q < queries; ++q)
        sum +=
            map.irradiance({0.2 + 0.6 * rng.uniform(), 0.2 + 0.6 * rng.uniform(), 0}, {0, 0, 1}).g;
    // 1 W over 1 m²; the mean of 2,000 estimates of 49 photons each: sd 1/sqrt(49 * 2000)
    // would hold for independent estimates, and neighbouring ones share photons: 1%.
    EXPECT_NEAR(sum / queries, 1.0, 0.01);
}
