// The Radiance export of `radsim bench effort`: the .rad text itself, and —
// where Radiance is installed (scripts/install-radiance.sh) — Radiance's own
// irradiance under a square lamp against the closed form (Howell B-3), which
// proves the units (L = M/pi), the orientation and the sensor format.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/glazing.h"
#include "core/photometry.h"
#include "core/radiance_export.h"
#include "core/scene_reader.h"
#include "core/sky.h"
#include "test_util.h"

using namespace radsim;

namespace {

// A directory of the running test's own: ctest runs the tests of this file
// side by side, and one shared file would be read by both.
std::string test_dir() {
    const std::string dir = ::testing::TempDir() + "/radsim-radiance-" +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::create_directories(dir);
    return dir;
}

std::string read_all(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// A 1 m square lamp of exitance M facing down at z = 1 over a grey floor, and
// sensors on the floor under its centre and under a corner.
Scene lamp_over_floor(double M) {
    Scene s;
    int floor = test::grey(s, "floor", 0.4), lamp = test::grey(s, "lamp panel", 0.0, M);
    s.add_polygon(test::rect_z(-3, -3, 3, 3, 0, true, floor));
    s.add_polygon(test::rect_z(0, 0, 1, 1, 1, false, lamp));
    SensorSet set;
    set.name = "floor";
    set.points = {
        {{0.5, 0.5, 0.0}, {0, 0, 1}}, {{0.0, 0.0, 0.0}, {0, 0, 1}}, {{2.0, 0.5, 0.0}, {0, 0, 1}}};
    s.sensor_sets.push_back(set);
    return s;
}

std::string radiance_bin() {
    if (const char* e = std::getenv("RADSIM_RADIANCE")) return e;
    std::ifstream f(test::source_path(".venv-radiance/bin-dir"));
    std::string line;
    std::getline(f, line);
    return line;
}

}  // namespace

TEST(RadianceExport, MaterialsAndPolygons) {
    Scene s = lamp_over_floor(2 * M_PI);
    std::string dir = test_dir();
    write_radiance_scene(s, dir + "/t.rad");
    write_radiance_sensors(s, dir + "/t.pts");
    std::string rad = read_all(dir + "/t.rad");
    // Names without white space; the lamp's radiance is M / pi = 2 per channel.
    // One-sided: the plastic in front, black behind, on the sign of Rdot.
    EXPECT_NE(rad.find("void plastic m0_floor_front\n0\n0\n5 0.4 0.4 0.4 0 0"), std::string::npos)
        << rad;
    EXPECT_NE(rad.find("void mixfunc m0_floor\n4 m0_floor_front radsim_black if(Rdot,1,0) .\n0\n0"),
              std::string::npos);
    EXPECT_LT(rad.find("void plastic radsim_black"), rad.find("void mixfunc m0_floor"));
    EXPECT_NE(rad.find("void light m1_lamp_panel\n0\n0\n3 2 2 2"), std::string::npos) << rad;
    EXPECT_NE(rad.find("m0_floor polygon p0\n0\n0\n12\n"), std::string::npos);
    EXPECT_NE(rad.find("m1_lamp_panel polygon p1\n"), std::string::npos);
    EXPECT_EQ(read_all(dir + "/t.pts"), "0.5 0.5 0 0 0 1\n0 0 0 0 0 1\n2 0.5 0 0 0 1\n");
}

// Radiance's irradiance at the scene's sensors (rtrace -I with `options`), or
// empty when Radiance is not installed.
std::vector<double> radiance_irradiance(const Scene& s, const std::string& options) {
    const std::string bin = radiance_bin();
    struct stat st {};
    if (bin.empty() || ::stat((bin + "/rtrace").c_str(), &st) != 0) return {};
    std::string dir = test_dir();
    write_radiance_scene(s, dir + "/lamp.rad");
    write_radiance_sensors(s, dir + "/lamp.pts");
    std::string env = "RAYPATH=.:" + bin.substr(0, bin.rfind('/')) + "/lib ";
    std::string cmd = env + bin + "/oconv " + dir + "/lamp.rad > " + dir + "/lamp.oct && " + env +
                      bin + "/rtrace -h -I+ -w " + options + " " + dir + "/lamp.oct < " + dir +
                      "/lamp.pts > " + dir + "/lamp.out";
    if (std::system(cmd.c_str()) != 0) ADD_FAILURE() << cmd;
    std::ifstream f(dir + "/lamp.out");
    std::vector<double> out;
    double r, g, b;
    while (f >> r >> g >> b) {
        EXPECT_DOUBLE_EQ(r, g);
        EXPECT_DOUBLE_EQ(r, b);
        out.push_back(r);
    }
    return out;
}

TEST(RadianceExport, RadianceAgreesWithTheClosedForm) {
    const double M = 10.0;
    std::vector<double> got = radiance_irradiance(lamp_over_floor(M), "-ab 0 -ds 0.005 -dj 0");
    if (got.empty())
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_RADIANCE",
                                    "Radiance not installed (bash scripts/install-radiance.sh)");
    ASSERT_EQ(got.size(), 3u);
    // Direct irradiance E = M F: centre = 4 corners of 0.5 x 0.5; corner; beside (x = 2: 2 m to 1 m
    // minus 1 m).
    const double exact[3] = {4 * M * test::howell_point_corner_rectangle(0.5, 0.5, 1.0),
                             M * test::howell_point_corner_rectangle(1, 1, 1),
                             M *
                                 (test::howell_point_corner_rectangle(2, 0.5, 1) -
                                  test::howell_point_corner_rectangle(1, 0.5, 1)) *
                                 2};
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], exact[k], 0.01 * exact[k]) << "sensor " << k;
}

// One-sided as in radsim: a sensor facing the floor sees its lit front, and
// nothing when the floor is turned over (its back lit, black).
TEST(RadianceExport, OneSidedSurfacesAreBlackBehind) {
    for (bool turned : {false, true}) {
        Scene s = lamp_over_floor(10.0);
        if (turned) std::reverse(s.polygons[0].vertices.begin(), s.polygons[0].vertices.end());
        s.sensor_sets[0].points = {{{0.5, 0.5, 0.5}, {0, 0, -1}}};
        std::vector<double> got = radiance_irradiance(s, "-ab 1 -ad 1024 -aa 0");
        if (got.empty())
            RADSIM_SKIP_UNLESS_REQUIRED(
                "RADSIM_REQUIRE_RADIANCE",
                "Radiance not installed (bash scripts/install-radiance.sh)");
        ASSERT_EQ(got.size(), 1u);
        if (turned)
            EXPECT_EQ(got[0], 0.0);
        else
            EXPECT_GT(got[0], 0.1);
    }
}

namespace {

// The lamp over the floor (M = 10, the floor black) with a 6 m square pane
// between them at z = 0.5: clear glass of normal transmittance 0.88, or
// diffusing glass of 0.5.
Scene lamp_over_pane(bool clear) {
    Scene s = lamp_over_floor(10.0);
    s.materials[0].reflectance = Rgb(0.0);
    Material pane;
    pane.name = clear ? "clear pane" : "opal pane";
    pane.reflectance = Rgb(0.08);
    pane.two_sided = true;
    (clear ? pane.transmittance : pane.diffuse_transmittance) = Rgb(clear ? 0.88 : 0.5);
    s.materials.push_back(pane);
    s.add_polygon(test::rect_z(-3, -3, 3, 3, 0.5, true, int(s.materials.size()) - 1));
    return s;
}

// Midpoint sums over the 1 m lamp (z = 1) of L cos cos / r² at a point x
// under it, each term times w(cos), w the pane's transmittance (clear) or 1.
template <class W>
double lamp_irradiance(const Vec3& x, int steps, W w) {
    const double L = 10.0 / M_PI, dA = 1.0 / (steps * steps);
    double e = 0;
    for (int i = 0; i < steps; ++i)
        for (int j = 0; j < steps; ++j) {
            const Vec3 d = Vec3((i + 0.5) / steps, (j + 0.5) / steps, 1.0) - x;
            const double r2 = dot(d, d), c = d.z / std::sqrt(r2);
            e += L * w(c) * c * c / r2 * dA;
        }
    return e;
}

}  // namespace

// Clear glazing through the .cal of its transmittance: Radiance's direct
// light through the pane is the lamp's, each direction times the pane's
// transmittance at its incidence (a quadrature of core/glazing.h's curve).
TEST(RadianceExport, ClearGlazingTransmitsByItsAngularCurve) {
    const Scene s = lamp_over_pane(true);
    std::vector<double> got = radiance_irradiance(s, "-ab 0 -ds 0.002 -dj 0");
    if (got.empty())
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_RADIANCE",
                                    "Radiance not installed (bash scripts/install-radiance.sh)");
    ASSERT_EQ(got.size(), 3u);
    const std::string rad = read_all(test_dir() + "/lamp.rad");
    EXPECT_NE(rad.find("void BRTDfunc m2_clear_pane\n10 0 0 0 radsim_tau("), std::string::npos)
        << rad;
    for (int k = 0; k < 3; ++k) {
        const Vec3 x = s.sensor_sets[0].points[size_t(k)].position;
        const double want =
            lamp_irradiance(x, 400, [](double c) { return clear_glass_transmittance(0.88, c); });
        std::printf("sensor %d: Radiance %.5g, quadrature %.5g (%+.2f%%)\n", k, got[size_t(k)],
                    want, 100 * (got[size_t(k)] - want) / want);
        EXPECT_NEAR(got[size_t(k)], want, 0.01 * want) << "sensor " << k;
    }
}

// Diffusing glazing: what the pane's top receives, H, leaves its bottom as
// Lambertian radiance tau H / pi, seen by Radiance's view rays from below
// (-I-: radiance, not irradiance) against the lamp's quadrature at the
// point each ray meets. (Radiance's own irradiance under the pane, -I+ -ab
// 1, is not a reference here: it moves by 40% with -ad, 1.50 at 128 and
// 2.12 at 1024 under the lamp's centre, where the direct rays read the
// pane's radiance exactly.)
TEST(RadianceExport, DiffusingGlazingSendsOnItsDiffuseTransmittance) {
    Scene s = lamp_over_pane(false);
    // Rays straight up from 0.1 m under the pane: the "normal" is the direction.
    s.sensor_sets[0].points = {
        {{0.5, 0.5, 0.4}, {0, 0, 1}}, {{0.0, 0.0, 0.4}, {0, 0, 1}}, {{2.0, 0.5, 0.4}, {0, 0, 1}}};
    std::vector<double> got = radiance_irradiance(s, "-I- -ab 0 -ds 0.005 -dj 0");
    if (got.empty())
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_RADIANCE",
                                    "Radiance not installed (bash scripts/install-radiance.sh)");
    ASSERT_EQ(got.size(), 3u);
    const std::string rad = read_all(test_dir() + "/lamp.rad");
    EXPECT_NE(rad.find("void BRTDfunc m2_opal_pane\n10 0 0 0 0 0 0 0 0 0 .\n0\n9 0.08 0.08 0.08 "
                       "0.08 0.08 0.08 0.5 0.5 0.5\n"),
              std::string::npos)
        << rad;
    for (int k = 0; k < 3; ++k) {
        Vec3 x = s.sensor_sets[0].points[size_t(k)].position;
        x.z = 0.5;
        const double want = 0.5 * lamp_irradiance(x, 400, [](double) { return 1.0; }) / M_PI;
        std::printf("ray %d: Radiance %.5g, quadrature %.5g (%+.2f%%)\n", k, got[size_t(k)], want,
                    100 * (got[size_t(k)] - want) / want);
        // 1%: Radiance's direct light from the polygon lamp reads 0.43% over
        // Howell's closed form 0.5 m under its centre, pane or not.
        EXPECT_NEAR(got[size_t(k)], want, 0.01 * want) << "ray " << k;
    }
}

// Luminaires: spheres of `light` whose brightdata is the luminaire's
// intensity. Radiance's direct light at points under the IES downlight
// (turned 30 degrees about its aim, so that the table's azimuth counts) and
// an isotropic point against I cos / r² from radsim's own intensity.
TEST(RadianceExport, LuminairesLightByTheirIntensity) {
    Scene s = read_scene_text(R"({"radsim": 1,
      "materials": {"black": {"reflectance": 0}},
      "surfaces": [{"polygon": [[-4, -4, 0], [4, -4, 0], [4, 4, 0], [-4, 4, 0]], "material": "black"}],
      "sensors": [{"name": "p", "points": [[0, 0, 0, 0, 0, 1], [1, 0.5, 0, 0, 0, 1],
                                           [-0.7, 1.2, 0, 0, 0, 1], [0.3, -1.5, 0, 0, 0, 1]]}],
      "luminaires": [{"file": "downlight.ies", "position": [0, 0, 2.5], "rotate_deg": 30},
                     {"point": {"lumens": 500}, "position": [2, 2, 1]}]})",
                              test::source_path("tests/data/photometry/room.json"));
    std::vector<double> got = radiance_irradiance(s, "-ab 0 -ds 0.01 -dj 0");
    if (got.empty())
        RADSIM_SKIP_UNLESS_REQUIRED("RADSIM_REQUIRE_RADIANCE",
                                    "Radiance not installed (bash scripts/install-radiance.sh)");
    ASSERT_EQ(got.size(), 4u);
    for (size_t k = 0; k < got.size(); ++k) {
        const Vec3 x = s.sensor_sets[0].points[k].position;
        double want = 0;
        for (const Luminaire& l : s.luminaires) {
            const Vec3 d = l.position - x;
            const double r2 = dot(d, d);
            want += l.candela(-d / std::sqrt(r2)) / kLuminousEfficacy * d.z / std::sqrt(r2) / r2;
        }
        std::printf("sensor %zu: Radiance %.5g, I cos / r^2 %.5g (%+.2f%%)\n", k, got[k], want,
                    100 * (got[k] - want) / want);
        // 0.3%: the 1 degree table against the web's own interpolation.
        EXPECT_NEAR(got[k], want, 0.003 * want) << "sensor " << k;
    }
}

// The sky with radsim's distribution (a brightfunc of its own .cal), its
// ground and its sun: at points in free space (the only surface far below
// and aside), Radiance's irradiance facing up is the sky's E_h plus the
// beam's, and facing a wall's ways it is the quadrature of Sky::radiance
// over the hemisphere, sky and ground, plus the beam's.
TEST(RadianceExport, TheSkyIsRadsimsDistribution) {
    SkySettings clear;
    clear.type = "cie-clear";
    clear.general_type = 12;
    clear.has_sun = true;
    clear.sun.altitude_deg = 40;
    clear.sun.azimuth_deg = 200;
    clear.diffuse_horizontal_lux = 15000;
    clear.direct_normal_lux = 60000;
    SkySettings overcast;
    overcast.ground_reflectance = 0.3;
    for (const SkySettings* settings : {&overcast, &clear}) {
        Scene s;
        const int black = test::grey(s, "black", 0.0);
        s.add_polygon(test::rect_z(100, 100, 101, 101, -50, true, black));
        s.sky = *settings;
        SensorSet set;
        set.name = "p";
        set.points = {{{0, 0, 0}, {0, 0, 1}},
                      {{0, 0, 0}, {1, 0, 0}},
                      {{0, 0, 0}, {0, -1, 0}},
                      {{0, 0, 0}, normalize(Vec3(0.3, 0.5, -0.8))}};
        s.sensor_sets.push_back(set);
        std::vector<double> got =
            radiance_irradiance(s, "-ab 1 -ad 16384 -as 0 -aa 0 -lw 1e-7 -ds 0.01 -dj 0");
        if (got.empty())
            RADSIM_SKIP_UNLESS_REQUIRED(
                "RADSIM_REQUIRE_RADIANCE",
                "Radiance not installed (bash scripts/install-radiance.sh)");
        ASSERT_EQ(got.size(), 4u);
        const Sky sky(*settings);
        for (size_t k = 0; k < got.size(); ++k) {
            const Vec3 n = set.points[k].normal;
            // Midpoints over the sphere: 720 zenith by 1440 azimuth cells.
            const int nz = 720, na = 1440;
            double want = sky.beam_irradiance(n).g;
            for (int i = 0; i < nz; ++i) {
                const double z = (i + 0.5) * M_PI / nz;
                for (int j = 0; j < na; ++j) {
                    const double a = (j + 0.5) * 2 * M_PI / na;
                    const Vec3 d{std::sin(z) * std::cos(a), std::sin(z) * std::sin(a), std::cos(z)};
                    want += sky.radiance(d).g * std::max(0.0, dot(d, n)) * std::sin(z) *
                            (M_PI / nz) * (2 * M_PI / na);
                }
            }
            std::printf("%s, sensor %zu: Radiance %.5g, quadrature %.5g (%+.2f%%)\n",
                        settings->type.c_str(), k, got[k], want, 100 * (got[k] - want) / want);
            // 0.3%: Radiance's 16,384 ambient rays over a smooth sky.
            EXPECT_NEAR(got[k], want, 0.003 * want) << settings->type << ", sensor " << k;
        }
        if (settings == &clear) {
            const double eh = (clear.diffuse_horizontal_lux +
                               clear.direct_normal_lux * std::sin(40 * M_PI / 180)) /
                              kLuminousEfficacy;
            EXPECT_NEAR(got[0], eh, 0.01 * eh);
        } else {
            EXPECT_NEAR(got[0], 10000 / kLuminousEfficacy, 100 / kLuminousEfficacy);
        }
    }
}
