// The final-gather view of the radiosity solution against the path tracer's
// independent render of the same camera: image means within 2%, and a
// per-pixel z-test over both estimators' own variances (Šidák-corrected, as
// Mitsuba compares renders with references).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/error.h"
#include "core/image.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "solvers/radiosity/radiosity_solver.h"
#include "solvers/sensors/sensors.h"
#include "solvers/views/final_gather.h"
#include "solvers/views/path_tracer.h"
#include "test_util.h"

using namespace radsim;

namespace {

// Two-sided p-value of a standard normal z.
double p_value(double z) { return std::erfc(std::fabs(z) / std::sqrt(2.0)); }

void compare_views(const std::string& scene_name, double patch_area, int size) {
    Scene s = read_scene_file(test::source_path("data/" + scene_name + "/scene.json"));
    ASSERT_FALSE(s.cameras.empty());
    Camera cam = s.cameras[0];
    double aspect = double(cam.width) / cam.height;
    cam.height = size;
    cam.width = std::max(8, int(std::lround(size * aspect)));
    MeshingOptions mo;
    mo.max_patch_area = patch_area;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions fo;
    FormFactors ff = compute_form_factors(geo, fo);
    SolveOptions so;
    so.tolerance = 1e-5;
    RadiositySolution sol = solve_radiosity(mesh, ff, so);
    ASSERT_TRUE(sol.converged);

    RenderOptions po;
    po.spp = 512;
    po.seed = 11;
    Image pvar, gvar;
    Image path = render_path(geo, cam, po, nullptr, &pvar);
    RenderOptions go = po;
    go.spp = 128;
    go.seed = 12;
    Image gather = render_gather(geo, cam, sol.radiosity, go, true, nullptr, &gvar);

    double mp = 0, mg = 0, worst_p = 1;
    const size_t n = path.pixels.size();
    for (size_t i = 0; i < n; ++i) {
        double lp = luminance_y(path.pixels[i]), lg = luminance_y(gather.pixels[i]);
        mp += lp;
        mg += lg;
    }
    EXPECT_NEAR(mg / mp, 1.0, 0.02)
        << scene_name << ": gather mean " << mg / n << ", path mean " << mp / n;
    // Per pixel, green channel: z over both variances of the mean. A floor of
    // the image-average variance guards pixels whose few samples all missed the
    // heavy tail (their sample variance understates the truth).
    double avg_var = 0;
    for (size_t i = 0; i < n; ++i) avg_var += pvar.pixels[i].g / po.spp + gvar.pixels[i].g / go.spp;
    avg_var /= n;
    int over3 = 0;
    for (size_t i = 0; i < n; ++i) {
        double var =
            std::max(pvar.pixels[i].g / po.spp + gvar.pixels[i].g / go.spp, 0.25 * avg_var);
        double z = (gather.pixels[i].g - path.pixels[i].g) / std::sqrt(var);
        worst_p = std::min(worst_p, p_value(z));
        over3 += std::fabs(z) > 3;
    }
    // Šidák: family-wise 1% over n pixels.
    double alpha = 1 - std::pow(1 - 0.01, 1.0 / n);
    EXPECT_GT(worst_p, alpha) << scene_name << ": worst pixel p = " << worst_p << " (threshold "
                              << alpha << ")";
    // A normal z exceeds 3 in 0.27% of pixels; allow for the gather's patch discretisation.
    EXPECT_LT(over3, int(0.01 * n) + 2)
        << scene_name << ": " << over3 << " of " << n << " pixels beyond 3 sigma";
}

}  // namespace

TEST(Views, GatherAgreesWithPathTracerOnTheCornellBox) { compare_views("cornell-box", 0.0005, 48); }
TEST(Views, GatherAgreesWithPathTracerOnTheOffice) { compare_views("office", 0.05, 40); }

namespace {

// Sensors of the radiosity pipeline at the scene's default settings against
// path-traced irradiance at the same points (an independent estimator that
// shares only the geometry): within 2% plus the reference's own 3 sigma.
void compare_sensors(const std::string& scene_name, int max_points) {
    Scene s = read_scene_file(test::source_path("data/" + scene_name + "/scene.json"));
    MeshingOptions mo;
    mo.max_patch_area = s.settings.max_patch_area;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactors ff = compute_form_factors(geo, FormFactorOptions{});
    SolveOptions so;
    so.tolerance = s.settings.tolerance;
    RadiositySolution sol = solve_radiosity(mesh, ff, so);
    ASSERT_TRUE(sol.converged);
    // An even spread of the scene's sensor points.
    SensorSet pick;
    pick.name = "pick";
    for (auto& set : s.sensor_sets)
        for (size_t k = 0; k < set.points.size(); k += std::max<size_t>(1, set.points.size() / 6))
            pick.points.push_back(set.points[k]);
    if (int(pick.points.size()) > max_points) pick.points.resize(max_points);
    auto rad = compute_sensors(geo, {pick}, sol.radiosity, SensorOptions{});
    RenderOptions po;
    const int batches = 8, per_batch = 3000;
    int checked = 0;
    double worst = 0, worst_sigma = 0;
    for (size_t k = 0; k < pick.points.size(); ++k) {
        const SensorPoint& p = pick.points[k];
        double sum = 0, sum2 = 0;
        for (int b = 0; b < batches; ++b) {
            double e = luminance_y(
                path_traced_irradiance(geo, p.position, p.normal, per_batch, 1000 * k + b, po));
            sum += e;
            sum2 += e * e;
        }
        double ref = sum / batches;
        double sigma = std::sqrt(std::max(0.0, sum2 / batches - ref * ref) / (batches - 1));
        double got = luminance_y(rad[0][k].total());
        if (ref <= 1e-9) {
            EXPECT_LT(got, 1e-6) << scene_name << " point " << k;
            continue;
        }
        EXPECT_NEAR(got, ref, 0.02 * ref + 3 * sigma)
            << scene_name << " point " << k << " at " << to_string(p.position) << ": radiosity "
            << got << ", path traced " << ref << " ± " << sigma;
        if (std::fabs(got - ref) / ref > worst) {
            worst = std::fabs(got - ref) / ref;
            worst_sigma = sigma / ref;
        }
        ++checked;
    }
    std::printf(
        "[ sensors ] %s: %d points, worst |radiosity - path| / path = %.4f (reference sigma "
        "%.4f)\n",
        scene_name.c_str(), checked, worst, worst_sigma);
    EXPECT_GT(checked, 3);
}

}  // namespace

TEST(SensorAccuracy, OfficeWithinTwoPercentOfPathTracing) { compare_sensors("office", 16); }
TEST(SensorAccuracy, TwoRoomsWithinTwoPercentOfPathTracing) { compare_sensors("two-rooms", 16); }
TEST(SensorAccuracy, CornellBoxWithinTwoPercentOfPathTracing) {
    compare_sensors("cornell-box", 16);
}

namespace radsim {
namespace {

// OpenEXR: the linear values come back as the floats they were written as,
// row 0 at the top; a file that is not one is an input error naming it.
TEST(ExrImage, RoundTripsTheLinearValues) {
    Image img(7, 5);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) img.at(x, y) = Rgb(1e-6 * (x + 1), 3.5 * y, 1e5 + x * y);
    const std::string path = ::testing::TempDir() + "roundtrip.exr";
    {
        std::ofstream f(path, std::ios::binary);
        const std::string bytes = exr_data(img);
        f.write(bytes.data(), std::streamsize(bytes.size()));
    }
    const Image back = read_exr(path);
    ASSERT_EQ(back.width, 7);
    ASSERT_EQ(back.height, 5);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) {
            EXPECT_EQ(back.at(x, y).r, double(float(img.at(x, y).r)));
            EXPECT_EQ(back.at(x, y).g, double(float(img.at(x, y).g)));
            EXPECT_EQ(back.at(x, y).b, double(float(img.at(x, y).b)));
        }
    {
        std::ofstream f(::testing::TempDir() + "not.exr");
        f << "PF\n1 1\n-1\n";
    }
    try {
        read_exr(::testing::TempDir() + "not.exr");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not.exr"), std::string::npos) << e.what();
    }
}

// A fixed display mapping (--exposure-key) shows a brighter variant brighter;
// the automatic one normalises each image to its own log-average, so two
// variants a factor of two apart look the same.
TEST(ToneMap, AFixedKeyShowsLuminanceAlikeInEveryImage) {
    Image a(4, 4), b(4, 4);
    for (Rgb& p : a.pixels) p = Rgb(0.5);
    for (Rgb& p : b.pixels) p = Rgb(1.0);
    EXPECT_EQ(tone_map(a), tone_map(b));
    const double key = kLuminousEfficacy * 0.5;  // a's luminance, cd/m²
    const std::vector<uint8_t> fa = tone_map(a, 0, key), fb = tone_map(b, 0, key);
    // The key is middle grey: 0.18 / (1 + 0.18) (Reinhard Eq. 3), sRGB-encoded.
    const int grey = int(std::lround(255 * srgb_encode(0.18 / 1.18)));
    for (uint8_t v : fa) EXPECT_EQ(int(v), grey);
    for (uint8_t v : fb) EXPECT_EQ(int(v), int(std::lround(255 * srgb_encode(0.36 / 1.36))));
    EXPECT_GT(fb[0], fa[0]);
    // One stop of --exposure on top doubles the key's scale.
    EXPECT_EQ(tone_map(a, 1, key), fb);
}

}  // namespace
}  // namespace radsim
