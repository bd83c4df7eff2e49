// Progressive rendering and the noise estimate every render reports
// (solvers/views/progressive.h): passes continue one sample sequence, so
// that two passes are the render of their sum; the estimate from the two
// halves matches the true error where the answer is known (the white
// furnace, for the path, light and bidirectional tracers); a target is met
// and a budget stops the passes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/camera.h"
#include "core/photometry.h"
#include "meshing/mesher.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/views/bidirectional.h"
#include "solvers/views/light_tracer.h"
#include "solvers/views/path_tracer.h"
#include "solvers/views/progressive.h"
#include "test_util.h"
#include "view_scenes.h"

using namespace radsim;

namespace {

constexpr double kRho = 0.8, kLe = 1.0, kExact = kLe / (1 - kRho);

struct Furnace {
    test::MeshedScene meshed{test::furnace_scene(kRho, kLe), 0.1};
    const SceneGeometry* geo = meshed.geo.get();
    Camera cam = test::furnace_camera(40, 30);
};

const Furnace& furnace() {
    static Furnace f;
    return f;
}

struct Method {
    const char* name;
    Image (*render)(const SceneGeometry&, const Camera&, const RenderOptions&, RenderStats*,
                    Image*);
};
void PrintTo(const Method& m, std::ostream* os) { *os << m.name; }

class Progressive : public ::testing::TestWithParam<Method> {
  protected:
    RenderPass pass() const {
        const Furnace& f = furnace();
        const Method m = GetParam();
        return [&f, m](const RenderOptions& o, RenderStats* st, Image* v) {
            return m.render(*f.geo, f.cam, o, st, v);
        };
    }
};

INSTANTIATE_TEST_SUITE_P(Methods, Progressive,
                         ::testing::Values(Method{"path", render_path},
                                           Method{"light", render_light},
                                           Method{"bidirectional", render_bidirectional}),
                         [](const ::testing::TestParamInfo<Method>& i) {
                             return std::string(i.param.name);
                         });

}  // namespace

// Two halves of 16 samples are the render of 32, to rounding.
TEST_P(Progressive, PassesContinueOneSampleSequence) {
    RenderOptions o;
    o.spp = 32;
    o.seed = 9;
    const Image whole = GetParam().render(*furnace().geo, furnace().cam, o, nullptr, nullptr);
    ProgressiveResult r;
    const Image halves = render_progressive(pass(), o, HUGE_VAL, 32, nullptr, nullptr, &r);
    EXPECT_EQ(r.spp, 32);
    EXPECT_EQ(r.passes, 2);
    for (size_t i = 0; i < whole.pixels.size(); ++i)
        ASSERT_NEAR(halves.pixels[i].g, whole.pixels[i].g, 1e-12 * whole.pixels[i].g) << i;
}

// The estimate against the same statistic of the true error, L_e/(1-rho)
// being every pixel's answer: within a third either way (the statistic of
// 1,200 pixels from 25-pixel windows varies by about a tenth).
TEST_P(Progressive, TheNoiseEstimateIsTheTrueError) {
    Image exact(furnace().cam.width, furnace().cam.height);
    for (Rgb& p : exact.pixels) p = Rgb(kExact);
    for (const int spp : {16, 128}) {
        RenderOptions o;
        o.spp = spp;
        o.seed = 3;
        ProgressiveResult r;
        const Image img = render_progressive(pass(), o, HUGE_VAL, spp, nullptr, nullptr, &r);
        const double truth = relative_error_p95(img, exact);
        std::printf("[ noise    ] %s at %d spp: estimate %.4f, true %.4f (ratio %.2f)\n",
                    GetParam().name, spp, r.noise, truth, r.noise / truth);
        EXPECT_GT(r.noise, 0.0);
        EXPECT_NEAR(r.noise / truth, 1.0, 1.0 / 3);
    }
}

// A target is met (and the true error is near it); a budget stops the
// passes at exactly its samples, the target not met.
TEST_P(Progressive, ATargetIsMetAndABudgetStopsThePasses) {
    Image exact(furnace().cam.width, furnace().cam.height);
    for (Rgb& p : exact.pixels) p = Rgb(kExact);
    RenderOptions o;
    o.spp = 8;
    o.seed = 4;
    ProgressiveResult r;
    const Image img = render_progressive(pass(), o, 0.05, 1 << 14, nullptr, nullptr, &r);
    const double truth = relative_error_p95(img, exact);
    std::printf("[ noise    ] %s to 5%%: %d spp in %d passes, estimate %.4f, true %.4f\n",
                GetParam().name, r.spp, r.passes, r.noise, truth);
    EXPECT_TRUE(r.met);
    EXPECT_LE(r.noise, 0.05);
    EXPECT_LT(truth, 0.05 * 4 / 3);
    EXPECT_EQ(r.spp & (r.spp - 1), 0) << "8 spp doubled: a power of two";
    o.spp = 16;
    const Image cut = render_progressive(pass(), o, 1e-6, 48, nullptr, nullptr, &r);
    EXPECT_FALSE(r.met);
    EXPECT_EQ(r.spp, 48);
    EXPECT_EQ(r.passes, 4);  // 8 + 8, then 16, then the 16 left of 32
}

// Halves at +10% and -10% of a uniform image: 10% noise exactly; equal
// halves: none; a black image: none.
TEST(NoiseEstimate, HalvesTenPercentApartAreTenPercentNoise) {
    Image a(20, 10), b(20, 10), black(20, 10);
    for (Rgb& p : a.pixels) p = Rgb(1.1);
    for (Rgb& p : b.pixels) p = Rgb(0.9);
    EXPECT_NEAR(half_difference_noise(a, 8, b, 8), 0.1, 1e-12);
    EXPECT_EQ(half_difference_noise(a, 8, a, 8), 0.0);
    EXPECT_EQ(half_difference_noise(black, 8, black, 8), 0.0);
    // Unequal halves: (A - B)² n_A n_B / n² is the mean's variance.
    EXPECT_NEAR(half_difference_noise(a, 1, b, 3),
                std::sqrt(0.04 * 3 / 16) / (1.1 * 0.25 + 0.9 * 0.75), 1e-12);
}
