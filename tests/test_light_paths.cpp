// The estimators whose paths start at the light: light tracing
// (solvers/views/light_tracer.h) and bidirectional path tracing
// (bidirectional.h), and the sampling they start with
// (solvers/lights/intensity_sampler.h, emission_sampler.h), against exact
// answers and against the path tracer, which estimates the same pixel
// measurement: the white furnace, the Cornell box, a room lit by a spot,
// an IES downlight and a point, and a lamp seen through a glass partition. Per-pixel z-tests over
// both estimators' own variances, Šidák-corrected over the pixels (family-wise 1%), and a z-test of
// the image means.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "core/camera.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "meshing/mesher.h"
#include "solvers/lights/emission_sampler.h"
#include "solvers/lights/intensity_sampler.h"
#include "solvers/lights/point_lights.h"
#include "solvers/views/bidirectional.h"
#include "solvers/views/light_tracer.h"
#include "solvers/views/path_tracer.h"
#include "test_util.h"
#include "view_scenes.h"

using namespace radsim;

namespace {

double p_value(double z) { return std::erfc(std::fabs(z) / std::sqrt(2.0)); }

Camera make_camera(Vec3 eye, Vec3 target, double fov, int w, int h) {
    Camera c;
    c.name = "test";
    c.eye = eye;
    c.target = target;
    c.up = {0, 0, 1};
    c.fov_deg = fov;
    c.width = w;
    c.height = h;
    return c;
}

using Meshed = test::MeshedScene;

using Renderer = Image (*)(const SceneGeometry&, const Camera&, const RenderOptions&, RenderStats*,
                           Image*);

// The image of `render` (light tracing or bidirectional) against the path
// tracer's, green channel. `min_pixel_var`: a floor on a pixel's variance
// as a share of the image average, for pixels whose few contributions all
// missed the heavy tail.
void expect_same_image(const char* method, Renderer render, const Meshed& s, const Camera& cam,
                       int light_spp, int path_spp, double min_pixel_var = 0.25) {
    RenderOptions lo;
    lo.spp = light_spp;
    lo.seed = 21;
    lo.luminaires = s.lights.get();
    RenderStats ls;
    Image lvar;
    const Image light = render(*s.geo, cam, lo, &ls, &lvar);
    ASSERT_EQ(ls.invalid_samples, 0u);
    const size_t n = light.pixels.size();
    // The path tracer in kBatches renders of its own seeds. Its variances
    // understate the truth where one luminaire of several is chosen by flux
    // per vertex (a spot's beam then adds its light rarely and much: on the
    // lit room the image mean's spread over seeds is twice what the pixels'
    // variances say), so its image mean's variance is the batches' spread.
    constexpr int kBatches = 8;
    RenderOptions po = lo;
    po.spp = std::max(1, path_spp / kBatches);
    Image path(light.width, light.height), pvar(light.width, light.height);
    std::vector<double> batch_means;
    RenderStats ps;
    for (int k = 0; k < kBatches; ++k) {
        po.seed = 100 + uint64_t(k);
        Image v;
        const Image b = render_path(*s.geo, cam, po, &ps, &v);
        ASSERT_EQ(ps.invalid_samples, 0u);
        double m = 0;
        for (size_t i = 0; i < n; ++i) {
            path.pixels[i] += b.pixels[i] / kBatches;
            pvar.pixels[i] += v.pixels[i] / kBatches;  // per sample; the pixel's: / (spp kBatches)
            m += b.pixels[i].g / double(n);
        }
        batch_means.push_back(m);
    }
    po.spp *= kBatches;
    double ml = 0, mp = 0, vp = 0;
    for (size_t i = 0; i < n; ++i) ml += light.pixels[i].g / double(n);
    for (double m : batch_means) mp += m / kBatches;
    for (double m : batch_means) vp += (m - mp) * (m - mp) / (kBatches - 1) / kBatches;
    // A light path lands in many pixels: the tracer gives its mean's variance.
    ASSERT_GE(ls.mean_variance.g, 0.0);
    // Student's t on about kBatches - 1 degrees of freedom: |t| >= 5 has p = 0.002.
    const double z_mean = (ml - mp) / std::sqrt(ls.mean_variance.g + vp);
    std::printf(
        "[ %-8s ] %s: image mean %.5g, path tracer %.5g (%+.2f%%), z %+.2f; %.2f s "
        "(%.2g paths/s) against %.2f s\n",
        method, s.scene.name.c_str(), ml, mp, 100 * (ml - mp) / mp, z_mean, ls.seconds,
        ls.samples / ls.seconds, ps.seconds * kBatches);
    EXPECT_LT(std::fabs(z_mean), 5.0);
    // Per pixel. A light-traced pixel is a sum over the paths that land in
    // it, so its variance estimate grows with its own value (a pixel whose
    // paths happened to be few reads low with a small variance, and its z
    // is not normal); the test takes the variance it would have at the path
    // tracer's value, the null hypothesis (a score test).
    auto light_var = [&](size_t i) {
        const double l = light.pixels[i].g, p = path.pixels[i].g;
        const double v = lvar.pixels[i].g / lo.spp;
        return l > 0 ? v * std::max(p, 0.0) / l : 0.0;
    };
    double avg_var = 0;
    for (size_t i = 0; i < n; ++i)
        avg_var += (light_var(i) + pvar.pixels[i].g / po.spp) / double(n);
    const double alpha = 1 - std::pow(0.99, 1.0 / double(n));
    double worst_p = 1;
    size_t worst = 0, over3 = 0;
    for (size_t i = 0; i < n; ++i) {
        const double var =
            std::max(light_var(i) + pvar.pixels[i].g / po.spp, min_pixel_var * avg_var);
        const double z = (light.pixels[i].g - path.pixels[i].g) / std::sqrt(var);
        over3 += std::fabs(z) > 3;
        if (p_value(z) < worst_p) worst_p = p_value(z), worst = i;
    }
    std::printf(
        "[ %-8s ] %s: worst pixel %zu: %.4g, path tracer %.4g, p = %.2g (Šidák %.2g); "
        "%zu of %zu beyond 3 sigma\n",
        method, s.scene.name.c_str(), worst, light.pixels[worst].g, path.pixels[worst].g, worst_p,
        alpha, over3, n);
    EXPECT_GT(worst_p, alpha);
    EXPECT_LT(over3, size_t(0.01 * double(n)) + 2);
}

}  // namespace

struct Method {
    const char* name;
    Renderer render;
    int spp;  // for the comparisons with the path tracer
};
void PrintTo(const Method& m, std::ostream* os) { *os << m.name; }

class FromTheLight : public ::testing::TestWithParam<Method> {};
INSTANTIATE_TEST_SUITE_P(Estimators, FromTheLight,
                         ::testing::Values(Method{"light", render_light, 256},
                                           Method{"bidirectional", render_bidirectional, 64}),
                         [](const ::testing::TestParamInfo<Method>& i) {
                             return std::string(i.param.name);
                         });

// A closed box that emits L_e and reflects rho everywhere: every pixel sees
// L_e / (1 - rho). Box and tent filters, power and uniform emitter choice.
TEST_P(FromTheLight, InTheWhiteFurnaceEveryPixelIsLeOverOneMinusRho) {
    constexpr double rho = 0.8, le = 1.0, exact = le / (1 - rho);
    const Meshed s(test::furnace_scene(rho, le), 0.1);
    const Camera cam = test::furnace_camera(32, 24);
    for (const PixelFilter filter : {PixelFilter::Box, PixelFilter::Tent})
        for (const bool power : {true, false}) {
            RenderOptions opt;
            opt.spp = 64;
            opt.seed = 5;
            opt.filter = filter;
            opt.power_light_selection = power;
            RenderStats st;
            Image var;
            const Image img = GetParam().render(*s.geo, cam, opt, &st, &var);
            ASSERT_EQ(st.invalid_samples, 0u);
            const double n = double(img.pixels.size());
            double mean = 0, mean_var = 0;  // mean_var: a pixel's, on average (a floor)
            for (size_t i = 0; i < img.pixels.size(); ++i) {
                mean += img.pixels[i].r / n;
                mean_var += 0.25 * var.pixels[i].r / opt.spp / n;
            }
            const double alpha = 1 - std::pow(0.99, 1 / n);
            double worst_p = 1, worst_v = 0;
            for (size_t i = 0; i < img.pixels.size(); ++i) {
                // The variance at the exact value (see expect_same_image).
                const double v =
                    img.pixels[i].r > 0 ? var.pixels[i].r / opt.spp * exact / img.pixels[i].r : 0.0;
                const double p =
                    p_value((img.pixels[i].r - exact) / std::sqrt(std::max(v, mean_var)));
                if (p < worst_p) worst_p = p, worst_v = img.pixels[i].r;
            }
            const double z_mean = (mean - exact) / std::sqrt(st.mean_variance.r);
            std::printf(
                "[ furnace  ] %s, %s filter, %s choice: mean %.5f (exact %.5f, z "
                "%+.2f), worst pixel %.4f p = %.2g (Šidák %.2g), %.1f rays/path\n",
                GetParam().name, filter == PixelFilter::Box ? "box" : "tent",
                power ? "power" : "uniform", mean, exact, z_mean, worst_v, worst_p, alpha,
                double(st.rays) / st.samples);
            EXPECT_LT(std::fabs(z_mean), 4.0);
            EXPECT_GT(worst_p, alpha);
        }
}

// The intensity sampler: its samples fall in its cells as often as their
// probabilities say (chi-square over groups of cells), and I(w) / pdf(w)
// averages to the web's flux, so that every lit direction has density.
TEST(IntensitySampler, SamplesFollowItsDensityAndWeighTheFlux) {
    const PhotometricWeb spot = spot_web(1000, 30, 5), iso = isotropic_web(100);
    for (const PhotometricWeb* web : {&spot, &iso}) {
        const IntensitySampler is(*web, 32, 64);
        // Groups of 2 x 4 cells: 16 x 16 bins, with their exact probabilities.
        const int gb = 2, gs = 4, nb = is.bands() / gb, ns = is.sectors() / gs;
        std::vector<double> expected(size_t(nb * ns), 0.0), observed(expected.size(), 0.0);
        for (int b = 0; b < is.bands(); ++b)
            for (int s = 0; s < is.sectors(); ++s)
                expected[size_t((b / gb) * ns + s / gs)] += is.cell_probability(b, s);
        Rng rng(77, 3);
        const int n = 400000;
        double flux = 0, flux2 = 0;
        for (int k = 0; k < n; ++k) {
            double pdf = 0;
            const Vec3 d = is.sample(rng.uniform(), rng.uniform(), rng.uniform(), &pdf);
            ASSERT_NEAR(length(d), 1, 1e-12);
            ASSERT_NEAR(pdf, is.pdf(d), 1e-9 * pdf);
            const double f = web->intensity(d) / pdf;
            flux += f;
            flux2 += f * f;
            const int b = std::clamp(int((d.z + 1) / 2 * is.bands()), 0, is.bands() - 1);
            double phi = std::atan2(d.y, d.x);
            if (phi < 0) phi += 2 * kPi;
            const int s = std::clamp(int(phi / (2 * kPi) * is.sectors()), 0, is.sectors() - 1);
            observed[size_t((b / gb) * ns + s / gs)] += 1;
        }
        // Bins expected below 5 are pooled (Cochran's rule).
        double chi2 = 0, pooled_e = 0, pooled_o = 0;
        int dof = -1;
        for (size_t i = 0; i < expected.size(); ++i) {
            const double e = expected[i] * n;
            if (e < 5) {
                pooled_e += e;
                pooled_o += observed[i];
                continue;
            }
            chi2 += (observed[i] - e) * (observed[i] - e) / e;
            ++dof;
        }
        if (pooled_e > 0) {
            chi2 += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
            ++dof;
        }
        // The 99.9% point of chi-square by the Wilson-Hilferty approximation.
        const double k = dof, z = 3.09;
        const double limit = k * std::pow(1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k)), 3);
        const double mean = flux / n, se = std::sqrt((flux2 / n - mean * mean) / n);
        std::printf(
            "[ intensity] chi2 %.1f on %d dof (limit %.1f); flux %.2f +- %.2f lm, web "
            "%.2f lm\n",
            chi2, dof, limit, mean, se, web->flux());
        EXPECT_LT(chi2, limit);
        EXPECT_NEAR(mean, web->flux(), 4 * se);
    }
}

TEST_P(FromTheLight, AgreesWithThePathTracerOnTheCornellBox) {
    Scene scene = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    Camera cam = scene.cameras[0];
    cam.width = 48;
    cam.height = 48 * scene.cameras[0].height / scene.cameras[0].width;
    const Meshed s(std::move(scene), 0.002);
    expect_same_image(GetParam().name, GetParam().render, s, cam, GetParam().spp, 256);
}

// A grey room lit by a spot on a wall, an IES downlight and an isotropic
// point: the luminaires' light leaves by their webs' intensities.
TEST_P(FromTheLight, AgreesWithThePathTracerUnderLuminaires) {
    const std::string dir = test::source_path("tests/data/photometry/");
    Scene scene = read_scene_text(R"({"radsim": 1, "name": "lit-room",
      "materials": {"grey": {"reflectance": 0.5}, "red": {"reflectance": [0.6, 0.1, 0.1]}},
      "surfaces": [{"box": {"min": [0, 0, 0], "max": [4, 4, 3]}, "material": "grey", "faces": "inward"},
                   {"box": {"min": [1.5, 1.5, 0], "max": [2.5, 2.5, 0.7]}, "material": "red"}],
      "luminaires": [{"spot": {"intensity_cd": 800, "cone_deg": 30, "falloff_deg": 5},
                      "position": [0.5, 2, 2.5], "aim": [1, 0, -0.3]},
                     {"file": "downlight.ies", "position": [3, 2.5, 2.9], "rotate_deg": 30},
                     {"point": {"lumens": 1000}, "position": [1, 3, 1.5]}]})",
                                  dir + "room.json");
    const Camera cam = make_camera({0.3, 0.3, 1.6}, {3, 3, 0.8}, 75, 40, 30);
    const Meshed s(std::move(scene), 0.25);
    expect_same_image(GetParam().name, GetParam().render, s, cam, GetParam().spp, 256);
}

// A lamp behind a clear glass partition, seen through it: the light's
// paths cross the pane (tau / (tau + rho)) and the camera's shadow rays
// take its transmittance.
TEST_P(FromTheLight, AgreesWithThePathTracerThroughGlass) {
    Scene scene = read_scene_text(R"({"radsim": 1, "name": "partition",
      "materials": {"grey": {"reflectance": 0.5},
                    "glass": {"reflectance": 0.08, "transmittance": 0.85},
                    "lamp": {"emission": {"lumens": 3000}}},
      "surfaces": [{"box": {"min": [0, 0, 0], "max": [4, 4, 3]}, "material": "grey", "faces": "inward"},
        {"polygon": [[2,0,0],[2,4,0],[2,4,3],[2,0,3]], "material": "glass"},
        {"polygon": [[0.5,1.5,2.99],[0.5,2.5,2.99],[1.5,2.5,2.99],[1.5,1.5,2.99]], "material": "lamp"}]})",
                                  "partition.json");
    const Camera cam = make_camera({3.8, 2.2, 1.4}, {0.5, 1.8, 1.8}, 70, 40, 30);
    const Meshed s(std::move(scene), 0.25);
    expect_same_image(GetParam().name, GetParam().render, s, cam, GetParam().spp, 256);
}

TEST_P(FromTheLight, SameSeedSameImageForAnyThreadCount) {
    Scene scene = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    Camera cam = scene.cameras[0];
    cam.width = 24;
    cam.height = 24;
    const Meshed s(std::move(scene), 0.01);
    RenderOptions opt;
    opt.spp = 8;
    opt.seed = 3;
    Image a, va;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = GetParam().render(*s.geo, cam, opt, nullptr, &va);
    }
    Image vb;
    const Image b = GetParam().render(*s.geo, cam, opt, nullptr, &vb);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        ASSERT_EQ(a.pixels[i].r, b.pixels[i].r) << i;
        ASSERT_EQ(va.pixels[i].g, vb.pixels[i].g) << i;
    }
    opt.seed = 4;
    const Image c = GetParam().render(*s.geo, cam, opt, nullptr, nullptr);
    size_t same = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) same += a.pixels[i].r == c.pixels[i].r;
    EXPECT_LT(same, a.pixels.size() / 10);
}
