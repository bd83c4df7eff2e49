// The path tracer and the final gather against answers known in closed form:
// the white furnace (a closed box that emits and reflects uniformly, where
// every radiance is L_e/(1-rho)), direct light from a square emitter
// (Lambert's point-to-polygon factor), and determinism across thread counts.
// Noisy results are judged by z-tests on the sample variance the renderer
// reports, with a Šidák correction where many pixels are tested at once.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "core/camera.h"
#include "core/photometry.h"
#include "meshing/mesher.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/views/final_gather.h"
#include "solvers/views/path_tracer.h"
#include "test_util.h"

namespace radsim {
namespace {

// Two-sided normal tail: P(|Z| >= z).
double two_sided_p(double z) { return std::erfc(std::fabs(z) / std::sqrt(2.0)); }

// Image mean of channel r and the standard error of that mean: pixels are
// independent, so Var(mean) = sum_i s_i² / (spp N²).
struct MeanEstimate {
    double mean = 0, sigma = 0;
};
MeanEstimate image_mean(const Image& img, const Image& var, int spp) {
    MeanEstimate e;
    double v = 0;
    for (size_t i = 0; i < img.pixels.size(); ++i) {
        e.mean += img.pixels[i].r;
        v += var.pixels[i].r / spp;
    }
    double n = double(img.pixels.size());
    e.mean /= n;
    e.sigma = std::sqrt(v) / n;
    return e;
}

Camera make_camera(Vec3 eye, Vec3 target, Vec3 up, double fov, int w, int h) {
    Camera c;
    c.name = "test";
    c.eye = eye;
    c.target = target;
    c.up = up;
    c.fov_deg = fov;
    c.width = w;
    c.height = h;
    return c;
}

TEST(Camera, PinholeGeometry) {
    Camera c = make_camera({1, 2, 3}, {1, 5, 3}, {0, 0, 1}, 60, 200, 100);
    Ray centre = camera_ray(c, 100, 50);
    EXPECT_NEAR(centre.dir.y, 1, 1e-12);
    EXPECT_NEAR(length(centre.dir), 1, 1e-12);
    EXPECT_TRUE(centre.org == c.eye);
    // Top edge, row 0: half the vertical field above the axis (+z is up).
    Ray top = camera_ray(c, 100, 0);
    EXPECT_NEAR(std::atan2(top.dir.z, top.dir.y) * 180 / kPi, 30, 1e-9);
    Ray bottom = camera_ray(c, 100, 100);
    EXPECT_NEAR(std::atan2(bottom.dir.z, bottom.dir.y) * 180 / kPi, -30, 1e-9);
    // Left edge: looking along +y with +z up, the image's right is +x; width/height = 2.
    Ray left = camera_ray(c, 0, 50);
    EXPECT_LT(left.dir.x, 0);
    EXPECT_NEAR(-left.dir.x / left.dir.y, 2 * std::tan(30 * kPi / 180), 1e-12);
    // Up parallel to the view direction still gives an orthonormal frame.
    Camera d = make_camera({0, 0, 0}, {0, 0, -1}, {0, 0, 1}, 45, 10, 10);
    CameraFrame f = make_camera_frame(d);
    EXPECT_NEAR(dot(f.right, f.forward), 0, 1e-12);
    EXPECT_NEAR(dot(f.up, f.forward), 0, 1e-12);
    EXPECT_TRUE(isfinite(camera_ray(d, 3, 7).dir));
}

// ---- white furnace ---------------------------------------------------------

constexpr double kRho = 0.8, kLe = 1.0;
constexpr double kFurnaceL = kLe / (1 - kRho);  // = 5 W/(m²·sr)

struct Furnace {
    Scene scene;
    PatchMesh mesh;
    std::unique_ptr<SceneGeometry> geo;
    Camera cam;
    Furnace() {
        int mat = test::grey(scene, "glow", kRho, kPi * kLe);  // exitance M = pi L_e
        scene.add_box({0, 0, 0}, {1, 1, 1}, mat, true, "furnace");
        MeshingOptions mo;
        mo.max_patch_area = 0.1;
        mesh = mesh_scene(scene, mo);
        geo = std::make_unique<SceneGeometry>(mesh);
        // From near a corner so the view takes in edges and corners, where offsets matter.
        cam = make_camera({0.2, 0.15, 0.3}, {0.9, 0.8, 0.6}, {0, 0, 1}, 90, 32, 24);
    }
};

const Furnace& furnace() {
    static Furnace f;
    return f;
}

struct FurnaceCase {
    const char* name;
    bool rr, power, nee;
    PixelFilter filter;
};
// Readable parameter in test listings (and stable: no pointer bytes).
void PrintTo(const FurnaceCase& c, std::ostream* os) { *os << c.name; }

class FurnacePath : public ::testing::TestWithParam<FurnaceCase> {};

TEST_P(FurnacePath, EveryPixelIsLeOverOneMinusRho) {
    const Furnace& f = furnace();
    const FurnaceCase c = GetParam();
    RenderOptions opt;
    opt.spp = 64;
    opt.seed = 42;
    opt.russian_roulette = c.rr;
    opt.power_light_selection = c.power;
    opt.next_event = c.nee;
    opt.filter = c.filter;
    RenderStats st;
    Image var;
    Image img = render_path(*f.geo, f.cam, opt, &st, &var);
    ASSERT_EQ(st.invalid_samples, 0u);
    MeanEstimate m = image_mean(img, var, opt.spp);
    double z = (m.mean - kFurnaceL) / m.sigma;
    std::printf(
        "[ furnace  ] %-22s mean %.5f  exact %.5f  sigma %.5f  z %+.2f  (%.2f Msamples/s, %.1f "
        "rays/sample)\n",
        c.name, m.mean, kFurnaceL, m.sigma, z, st.samples / st.seconds * 1e-6,
        double(st.rays) / double(st.samples));
    EXPECT_LT(std::fabs(z), 4.0) << "image mean " << m.mean << " vs " << kFurnaceL;
    // Per pixel, Šidák-corrected over the pixels (family-wise level 1%). The
    // per-sample distribution is skewed and heavy-tailed (geometric path lengths),
    // so 64 samples can understate a pixel's variance badly when its paths
    // happened to end early; under the null hypothesis every pixel has about the
    // same variance, so a pixel's own estimate is floored at the image average.
    const double n = double(img.pixels.size()), alpha = 1 - std::pow(0.99, 1 / n);
    double mean_var = 0;
    for (const Rgb& v : var.pixels) mean_var += v.r / n;
    int worst = 0;
    double worst_p = 1;
    for (size_t i = 0; i < img.pixels.size(); ++i) {
        const Rgb& p = img.pixels[i];
        EXPECT_EQ(p.r, p.g);  // grey scene: channels are the same numbers
        double s = std::sqrt(std::max(var.pixels[i].r, mean_var) / opt.spp);
        double pv = s > 0 ? two_sided_p((p.r - kFurnaceL) / s) : 1.0;
        if (pv < worst_p) worst_p = pv, worst = int(i);
    }
    std::printf("[ furnace  ] %-22s worst pixel %d: %.4f, p = %.2g (Šidák threshold %.2g)\n",
                c.name, worst, img.pixels[size_t(worst)].r, worst_p, alpha);
    EXPECT_GT(worst_p, alpha) << "pixel " << worst << " = " << img.pixels[size_t(worst)].r;
}

INSTANTIATE_TEST_SUITE_P(
    Variants, FurnacePath,
    ::testing::Values(FurnaceCase{"nee+mis, rr, power", true, true, true, PixelFilter::Box},
                      FurnaceCase{"nee+mis, no rr", false, true, true, PixelFilter::Box},
                      FurnaceCase{"nee+mis, uniform", true, false, true, PixelFilter::Box},
                      FurnaceCase{"bsdf only, rr", true, true, false, PixelFilter::Box},
                      FurnaceCase{"nee+mis, rr, tent", true, true, true, PixelFilter::Tent}),
    [](const ::testing::TestParamInfo<FurnaceCase>& i) { return std::to_string(i.index); });

TEST(FurnacePath, RussianRouletteOnAndOffAgree) {
    const Furnace& f = furnace();
    RenderOptions opt;
    opt.spp = 64;
    Image va, vb;
    opt.russian_roulette = true;
    opt.seed = 5;
    Image a = render_path(*f.geo, f.cam, opt, nullptr, &va);
    opt.russian_roulette = false;
    opt.seed = 6;
    Image b = render_path(*f.geo, f.cam, opt, nullptr, &vb);
    MeanEstimate ma = image_mean(a, va, opt.spp), mb = image_mean(b, vb, opt.spp);
    double z = (ma.mean - mb.mean) / std::hypot(ma.sigma, mb.sigma);
    std::printf("[ furnace  ] rr on %.5f ± %.5f, off %.5f ± %.5f, z %+.2f\n", ma.mean, ma.sigma,
                mb.mean, mb.sigma, z);
    EXPECT_LT(std::fabs(z), 4.0);
    EXPECT_LT(mb.sigma, ma.sigma);  // roulette trades variance for speed
}

TEST(FurnaceGather, GatherAndPreviewGiveBOverPi) {
    const Furnace& f = furnace();
    const double B = kPi * kLe / (1 - kRho);  // exact radiosity of every patch
    std::vector<Rgb> radiosity(f.mesh.size(), Rgb(B));
    RenderOptions opt;
    opt.spp = 16;
    Image var;
    Image g = render_gather(*f.geo, f.cam, radiosity, opt, true, nullptr, &var);
    MeanEstimate m = image_mean(g, var, opt.spp);
    double z = (m.mean - kFurnaceL) / m.sigma;
    std::printf("[ gather   ] per-pixel gather mean %.5f  exact %.5f  sigma %.5f  z %+.2f\n",
                m.mean, kFurnaceL, m.sigma, z);
    EXPECT_LT(std::fabs(z), 4.0);
    Image p = render_gather(*f.geo, f.cam, radiosity, opt, false);
    for (const Rgb& px : p.pixels) ASSERT_NEAR(px.r, kFurnaceL, 1e-9);
    EXPECT_THROW(render_gather(*f.geo, f.cam, std::vector<Rgb>(3), opt), std::invalid_argument);
}

// ---- direct light from a square emitter ------------------------------------

// A 4 × 4 m floor (rho 0.5) under a 0.5 m square emitter 1 m above, facing
// down, with rho 0: no light returns, so the floor's radiance is exactly
// rho/pi · M · F(x -> emitter). Open scene: shadow rays are cast.
TEST(DirectLight, MatchesPointToPolygonFactor) {
    Scene s;
    const double M = 10;
    int floor = test::grey(s, "floor", 0.5), lamp = test::grey(s, "lamp", 0.0, M);
    s.add_polygon(test::rect_z(-2, -2, 2, 2, 0, true, floor));
    s.add_polygon(test::rect_z(-0.25, -0.25, 0.25, 0.25, 1, false, lamp));
    // A dark tile far outside the lit region makes the scene non-convex, so that
    // shadow rays are cast, without changing the light anywhere the camera looks.
    s.add_polygon(test::rect_z(9.8, -0.2, 10.2, 0.2, 0.5, false, test::grey(s, "dark", 0.0)));
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    ASSERT_FALSE(geo.convex());
    // Looking straight down from the side, through the gap next to the lamp.
    Camera cam = make_camera({0.6, 0, 0.9}, {0.6, 0, 0}, {0, 1, 0}, 70, 16, 16);
    const Vec3 lamp_poly[4] = {
        {-0.25, -0.25, 1}, {-0.25, 0.25, 1}, {0.25, 0.25, 1}, {0.25, -0.25, 1}};
    Image expect(cam.width, cam.height);
    CameraFrame fr = make_camera_frame(cam);
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            // Pixel average of the exact radiance, by a 4 × 4 grid inside the pixel.
            double sum = 0;
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) {
                    Ray r = camera_ray(fr, x + (i + 0.5) / 4, y + (j + 0.5) / 4);
                    double t = -r.org.z / r.dir.z;
                    Vec3 p = r.org + r.dir * t;
                    sum += 0.5 * kInvPi * M * point_to_polygon_factor(p, {0, 0, 1}, lamp_poly, 4);
                }
            expect.at(x, y) = Rgb(sum / 16);
        }
    double emean = 0;
    for (const Rgb& p : expect.pixels) emean += p.r / expect.pixels.size();
    for (bool power : {true, false})
        for (bool nee : {true, false}) {
            if (!nee && !power) continue;  // without next-event estimation the light pmf is unused
            RenderOptions opt;
            opt.spp = nee ? 256 : 2048;
            opt.power_light_selection = power;
            opt.next_event = nee;
            Image var;
            Image img = render_path(geo, cam, opt, nullptr, &var);
            MeanEstimate m = image_mean(img, var, opt.spp);
            double z = (m.mean - emean) / m.sigma;
            std::printf("[ direct   ] %s %s: mean %.6f  exact %.6f  sigma %.6f  z %+.2f\n",
                        nee ? "nee+mis" : "bsdf   ", power ? "power  " : "uniform", m.mean, emean,
                        m.sigma, z);
            EXPECT_LT(std::fabs(z), 4.0);
        }
}

// ---- determinism -----------------------------------------------------------

TEST(PathTracer, SameSeedSameImageForAnyThreadCount) {
    const Furnace& f = furnace();
    RenderOptions opt;
    opt.spp = 8;
    opt.seed = 99;
    Image a;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = render_path(*f.geo, f.cam, opt);
    }
    Image b = render_path(*f.geo, f.cam, opt);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        ASSERT_EQ(a.pixels[i].r, b.pixels[i].r) << i;
        ASSERT_EQ(a.pixels[i].b, b.pixels[i].b) << i;
    }
    opt.seed = 100;
    Image c = render_path(*f.geo, f.cam, opt);
    size_t same = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) same += a.pixels[i].r == c.pixels[i].r;
    EXPECT_LT(same, a.pixels.size() / 10);
}

// ---- preview interpolation on two-sided patches ----------------------------

TEST(Preview, TwinSidesKeepTheirOwnRadiosity) {
    Scene s;
    int sheet = test::grey(s, "sheet", 0.5, 0.0, true);
    s.add_polygon(test::rect_z(-1, -1, 1, 1, 0, true, sheet));
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    std::vector<Rgb> B(mesh.size());
    for (size_t i = 0; i < mesh.size(); ++i) B[i] = mesh.is_twin[i] ? Rgb(2.0) : Rgb(1.0);
    RenderOptions opt;
    opt.spp = 2;
    Image top =
        render_gather(geo, make_camera({0, 0, 2}, {0, 0, 0}, {0, 1, 0}, 20, 8, 8), B, opt, false);
    Image bottom =
        render_gather(geo, make_camera({0, 0, -2}, {0, 0, 0}, {0, 1, 0}, 20, 8, 8), B, opt, false);
    for (const Rgb& p : top.pixels) ASSERT_NEAR(p.r, 1.0 * kInvPi, 1e-9);
    for (const Rgb& p : bottom.pixels) ASSERT_NEAR(p.r, 2.0 * kInvPi, 1e-9);
}

}  // namespace
}  // namespace radsim
