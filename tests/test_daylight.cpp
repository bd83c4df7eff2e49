// Daylight (issue 18; core/sky.h, solvers/lights/sky_light.h): the CIE
// overcast sky against its closed forms, its first shot and sensors on an
// unobstructed floor, a room lit through a window against path tracing, and
// the scene keys.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "core/sky.h"
#include "daylight_rooms.h"
#include "path_reference.h"
#include "pipeline/pipeline.h"
#include "solvers/views/path_tracer.h"
#include "test_util.h"

using namespace radsim;

namespace {

void solve(const Scene& s, RunResult& r) {
    RunOptions opt;
    opt.settings = s.settings;
    run_pipeline(s, opt, r);
}

// A 10 m floor at z = 0 under an overcast sky of 10,000 lx with a ground of
// 0.2; the points: 0.5 m over the floor facing up, 100 m beside it facing
// away from it (+x), on the floor facing up.
const char* kOpenFloor = R"({"radsim": 1, "name": "open",
  "materials": {"ground": {"reflectance": 0.2}},
  "surfaces": [{"polygon": [[0,0,0],[10,0,0],[10,10,0],[0,10,0]], "material": "ground"}],
  "sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 10000, "ground_reflectance": 0.2},
  "sensors": [{"name": "p", "points": [[5,5,0.5,0,0,1], [105,5,1,1,0,0], [5,5,0,0,0,1]]}],
  "settings": {"max_patch_area": 1}})";

// The window room (daylight_rooms.h) under `sky` (its keys), the three
// points the window tests read, and `settings` (a "settings" item or empty).
Scene window_room(const char* sky, const std::string& settings) {
    return read_scene_text(std::string(R"({"radsim": 1, "name": "window-room",
      "materials": {"grey": {"reflectance": 0.5}, "floor": {"reflectance": 0.3}},
      "surfaces": [)") + test::kWindowRoom +
                               "],\n" + sky + R"(,
      "sensors": [{"name": "p", "points": [[2, 1, 0.8, 0, 0, 1], [2, 3.5, 0.8, 0, 0, 1],
                                           [0.01, 2, 1.5, 1, 0, 0]]}])" +
                               settings + "}",
                           "window.json");
}

}  // namespace

// L = L_z (1 + 2 cos theta) / 3 integrates to E_h = 7 pi L_z / 9 over the
// hemisphere (midpoint rule, 400 x 800 cells, good to 1e-5 here); the
// horizon is a third of the zenith; the ground is rho_g E_h / pi.
TEST(Sky, TheOvercastSkyIntegratesToItsHorizontalIlluminance) {
    SkySettings ss;
    ss.diffuse_horizontal_lux = 12345;
    ss.ground_reflectance = 0.3;
    const Sky sky(ss);
    const int nt = 400, np = 800;
    double e = 0;
    for (int i = 0; i < nt; ++i)
        for (int j = 0; j < np; ++j) {
            const double t = (i + 0.5) * (kPi / 2) / nt, ph = (j + 0.5) * 2 * kPi / np;
            const Vec3 d{std::sin(t) * std::cos(ph), std::sin(t) * std::sin(ph), std::cos(t)};
            e += to_photometric(sky.radiance(d)) * std::cos(t) * std::sin(t) * (kPi / 2 / nt) *
                 (2 * kPi / np);
        }
    EXPECT_NEAR(e, 12345, 1e-5 * 12345);
    EXPECT_NEAR(sky.zenith_cd_m2(), 9 * 12345 / (7 * kPi), 1e-9);
    EXPECT_NEAR(to_photometric(sky.radiance({0, 0, 2})), sky.zenith_cd_m2(), 1e-9);
    EXPECT_NEAR(to_photometric(sky.radiance({1, 0, 1e-12})), sky.zenith_cd_m2() / 3, 1e-6);
    EXPECT_NEAR(to_photometric(sky.radiance({0.3, 0.1, -1})), 0.3 * 12345 / kPi, 1e-9);
}

// Every general sky type (ISO 15469) integrates to the diffuse horizontal
// illuminance it was given (a finer quadrature than the constructor's), is
// L_z at the zenith, and is brightest towards the sun where its indicatrix
// peaks there; types 1, 3 and 5 do not depend on the sun at all.
TEST(Sky, GeneralSkiesIntegrateToTheirHorizontalIlluminance) {
    for (int type = 1; type <= 15; ++type) {
        SkySettings ss;
        ss.type = "cie-15:" + std::to_string(type);
        ss.general_type = type;
        ss.diffuse_horizontal_lux = 20000;
        ss.has_sun = true;
        ss.sun = {35.0, 135.0};  // altitude, azimuth (south-east)
        const Sky sky(ss);
        const int nt = 400, np = 1600;
        double e = 0;
        for (int i = 0; i < nt; ++i)
            for (int j = 0; j < np; ++j) {
                const double t = (i + 0.5) * (kPi / 2) / nt, ph = (j + 0.5) * 2 * kPi / np;
                const Vec3 d{std::sin(t) * std::cos(ph), std::sin(t) * std::sin(ph), std::cos(t)};
                e += to_photometric(sky.radiance(d)) * std::cos(t) * std::sin(t) * (kPi / 2 / nt) *
                     (2 * kPi / np);
            }
        EXPECT_NEAR(e, 20000, 2e-4 * 20000) << "type " << type;
        EXPECT_NEAR(to_photometric(sky.radiance({0, 0, 1})), sky.zenith_cd_m2(),
                    1e-9 * sky.zenith_cd_m2())
            << "type " << type;
        const Vec3 sun = sky.sun_direction();
        EXPECT_NEAR(sun.z, std::sin(35 * kPi / 180), 1e-12);
        EXPECT_GT(sun.x, 0);                     // east is +x with north along +y
        EXPECT_LT(sun.y, 0);                     // south
        const Vec3 away{-sun.x, -sun.y, sun.z};  // the same altitude, opposite azimuth
        const double l_sun = to_photometric(sky.radiance(sun)),
                     l_away = to_photometric(sky.radiance(away));
        if (general_sky_needs_sun(type))
            EXPECT_GT(l_sun, 1.5 * l_away) << "type " << type;
        else
            EXPECT_NEAR(l_sun, l_away, 1e-9 * l_sun) << "type " << type;
    }
    // Type 12, the CIE standard clear sky, with the sun at 35 degrees: the
    // horizon opposite the sun is darker than the zenith, the circumsolar
    // sky many times brighter.
    SkySettings clear;
    clear.general_type = 12;
    clear.has_sun = true;
    clear.sun = {35.0, 180.0};
    const Sky c(clear);
    EXPECT_GT(to_photometric(c.radiance(c.sun_direction())), 5 * c.zenith_cd_m2());
}

// The sun over Karlsruhe (49.0 N, 8.4 E, UTC+1) by libnova: at the June
// solstice it culminates at 90 - 49.0 + 23.44 degrees, due south, at about
// 12:28 local time (12:00 UTC less 8.4 degrees of longitude, 34 min, plus
// the equation of time's 2 min, plus the zone's hour); at 07:00 it stands in
// the east. At the equinox the equation of time is 7.5 min: noon at 12:34.
TEST(Sky, TheSunStandsWhereTheAlmanacSays) {
    Site ka;
    ka.latitude = 49.0;
    ka.longitude = 8.4;
    ka.timezone = 1;
    const SunPosition noon = solar_position(ka, {2026, 6, 21, 12, 28, 0});
    EXPECT_NEAR(noon.altitude_deg, 90 - 49.0 + 23.44, 0.1);
    EXPECT_NEAR(noon.azimuth_deg, 180, 1.0);
    const SunPosition morning = solar_position(ka, {2026, 6, 21, 7, 0, 0});
    EXPECT_GT(morning.azimuth_deg, 60);
    EXPECT_LT(morning.azimuth_deg, 100);
    EXPECT_GT(morning.altitude_deg, 10);
    // The equinox: the noon altitude is the colatitude, within the day's
    // change of declination.
    const SunPosition equinox = solar_position(ka, {2026, 3, 20, 12, 34, 0});
    EXPECT_NEAR(equinox.altitude_deg, 90 - 49.0, 0.5);
}

// Nothing in the way: a point facing up reads E_h (daylight factor 100%), one
// facing sideways the vertical closed form E_h ((pi/6 + 4/9) / (7 pi / 9) +
// rho_g / 2) (half of the sky's gradation and half of the ground), and the
// floor's first shot is E_h on its top and rho_g E_h under it. The energy
// balance closes: the sky's power in is what lands.
TEST(Daylight, AnUnobstructedPointReadsTheSkyAndTheGround) {
    const Scene s = read_scene_text(kOpenFloor, "open.json");
    RunResult r;
    solve(s, r);
    const double eh = 10000;
    const double vertical = eh * ((kPi / 6 + 4.0 / 9) / (7 * kPi / 9) + 0.2 / 2);
    EXPECT_NEAR(to_photometric(r.sensors[0][0].total()), eh, 0.005 * eh);
    EXPECT_NEAR(to_photometric(r.sensors[0][1].total()), vertical, 0.005 * vertical);
    EXPECT_NEAR(to_photometric(r.sensors[0][2].total()), eh, 0.005 * eh);
    EXPECT_EQ(to_photometric(r.sensors[0][0].direct), 0.0);  // the sky is not "direct"
    double front = 0, area = 0;
    for (size_t i = 0; i < r.mesh.size(); ++i) {
        const double h = to_photometric(r.luminaires.irradiance[i]);
        EXPECT_NEAR(h, eh, 0.03 * eh) << "patch " << i;  // 64 rays, each its own direction
        front += h * r.mesh.area[i];
        area += r.mesh.area[i];
    }
    EXPECT_NEAR(front / area, eh, 0.003 * eh);
    EXPECT_NEAR(r.luminaires.back * kLuminousEfficacy, 0.2 * eh * area, 0.003 * 0.2 * eh * area);
    EXPECT_NEAR(r.energy.emitted, r.luminaires.front + r.luminaires.back, 1e-9 * r.energy.emitted);
    EXPECT_LT(r.energy.rel_error, 1e-9);
}

// A sky given by its date and time alone (model_sky_brightness), against
// formulas written independently of it:
// - the overcast sky's horizontal illuminance is Krochmann's
//   300 + 21000 sin a_s lx (IES RP-21), which the zenith luminance
//   8.6 sin a_s + 0.123 kcd/m² times 7 pi / 9 rounds to within 0.1%;
// - the clear sky's E_h / L_z is gensky's polynomial fit of the CIE clear
//   sky's integral, normsc(a_s) / F2 (Radiance, src/gen/gensky.c), against
//   radsim's midpoint rule over the distribution;
// - the clear sky's beam is 90,000 (1.147 - 0.147 / sin a_s) lx, and an
//   unobstructed floor point reads E_h + E_dn sin a_s, through the whole solve.
TEST(Daylight, ASkyGivenByItsDateAndTimeHasTheModelsBrightness) {
    auto scene = [](const std::string& sky) {
        std::string text = kOpenFloor;
        const size_t a = text.find("\"sky\""), b = text.find('}', a);
        text.replace(a, b + 1 - a, "\"sky\": " + sky);
        text.insert(text.find("\"sky\""),
                    R"("site": {"latitude": 49, "longitude": 8.4, "timezone": 1}, )");
        return read_scene_text(text, "open.json");
    };
    for (const char* time : {"08:00", "12:30", "17:00"}) {
        const Scene over = scene(std::string(R"({"type": "cie-overcast", "date": "2026-03-20",
                                                 "time": ")") +
                                 time + "\"}");
        const double sin_a = std::sin(over.sky->sun.altitude_deg * kPi / 180);
        const double krochmann = 300 + 21000 * sin_a;
        std::printf("overcast at %s: altitude %.2f, E_h %.6g lx (Krochmann %.6g)\n", time,
                    over.sky->sun.altitude_deg, over.sky->diffuse_horizontal_lux, krochmann);
        EXPECT_TRUE(over.sky->brightness_modelled);
        EXPECT_NEAR(over.sky->diffuse_horizontal_lux, krochmann, 1e-3 * krochmann);
        EXPECT_EQ(over.sky->direct_normal_lux, 0.0);
    }
    for (const char* time : {"08:00", "10:00", "13:30"}) {
        const Scene clear = scene(std::string(R"({"type": "cie-clear", "date": "2026-06-21",
                                                  "time": ")") +
                                  time + "\"}");
        const SkySettings& k = *clear.sky;
        const double alt = k.sun.altitude_deg * kPi / 180;
        const double zenith = 1000 * ((1.376 * 2.45 - 1.81) * std::tan(alt) + 0.38);
        const double x = (alt - kPi / 4) / (kPi / 4);
        const double normsc =
            2.766521 + x * (0.547665 + x * (-0.369832 + x * (0.009237 + x * 0.059229)));
        const double f2 = 0.274 * (0.91 + 10 * std::exp(-3 * (kPi / 2 - alt)) +
                                   0.45 * std::sin(alt) * std::sin(alt));
        const double gensky_eh = zenith * normsc / f2;
        const double beam = 90000 * (1.147 - 0.147 / std::sin(alt));
        std::printf("clear at %s: altitude %.2f, E_h %.6g lx (gensky %.6g, %+.3f%%), E_dn %.6g\n",
                    time, k.sun.altitude_deg, k.diffuse_horizontal_lux, gensky_eh,
                    100 * (k.diffuse_horizontal_lux / gensky_eh - 1), k.direct_normal_lux);
        EXPECT_NEAR(Sky(k).zenith_cd_m2(), zenith, 1e-9 * zenith);
        EXPECT_NEAR(k.diffuse_horizontal_lux, gensky_eh, 0.005 * gensky_eh);
        EXPECT_NEAR(k.direct_normal_lux, beam, 1e-9 * beam);
    }
    // A turbidity raises the clear sky's zenith; a beam that is given is kept.
    const Scene hazy = scene(R"({"type": "cie-clear", "date": "2026-06-21", "time": "10:00",
                                 "turbidity": 4, "direct_normal_lux": 50000})");
    const double alt = hazy.sky->sun.altitude_deg * kPi / 180;
    EXPECT_NEAR(Sky(*hazy.sky).zenith_cd_m2(), 1000 * ((1.376 * 4 - 1.81) * std::tan(alt) + 0.38),
                1e-6);
    EXPECT_EQ(hazy.sky->direct_normal_lux, 50000);
    RunResult r;
    solve(hazy, r);
    const double want = hazy.sky->diffuse_horizontal_lux + 50000 * std::sin(alt);
    EXPECT_NEAR(to_photometric(r.sensors[0][0].total()), want, 0.005 * want);
    EXPECT_LT(r.energy.rel_error, 1e-6);
}

// A 4 x 4 x 3 m grey room with a 2 x 1.2 m opening in one wall (no glass):
// the sensors' sky and reflected light against the path tracer's estimate
// (independent: it follows paths out of the opening to the sky), at points
// near and far from the opening and on a wall.
TEST(Daylight, ARoomLitThroughAWindowAgreesWithPathTracing) {
    // Under the overcast sky, and under the clear sky with the sun in front of
    // the opening (it faces south: -y, north being +y) and high at noon.
    const char* const skies[] = {
        R"("sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 10000, "ground_reflectance": 0.2})",
        R"("site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
      "sky": {"type": "cie-clear", "date": "2026-06-21", "time": "12:28", "diffuse_horizontal_lux": 15000})"};
    for (const char* sky : skies) {
        const Scene s = window_room(sky, R"(, "settings": {"max_patch_area": 0.1})");
        RunResult r;
        solve(s, r);
        EXPECT_LT(r.energy.rel_error, 1e-6);
        EXPECT_GT(r.energy.escaped, 0.0);  // light reflected back out of the opening
        // A million paths: 200,000 stray by 1.1% at the back of the room.
        test::expect_path_traced(s, r, 1000000, 11, 0.0075);
    }
}

// The same room without the stored matrix (--matrix-free): the sky's and
// the sun's first shot starts the shooting, the balance closes and the
// sensors agree with the stored matrix's solve.
TEST(Daylight, WithoutTheStoredMatrixTheSkysFirstShotStartsTheShooting) {
    const Scene s = window_room(R"("site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
      "sky": {"type": "cie-clear", "date": "2026-06-21", "time": "12:28", "diffuse_horizontal_lux": 15000})",
                                R"(, "settings": {"max_patch_area": 0.1})");
    RunResult stored, free;
    solve(s, stored);
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.matrix_free = true;
    run_pipeline(s, opt, free);
    ASSERT_TRUE(free.matrix_free);
    EXPECT_NEAR(free.energy.emitted, stored.energy.emitted, 1e-9 * stored.energy.emitted);
    EXPECT_LT(free.energy.rel_error, 1e-5);
    EXPECT_NEAR(free.energy.escaped, stored.energy.escaped, 0.01 * stored.energy.escaped);
    for (size_t k = 0; k < stored.sensors[0].size(); ++k) {
        const double a = to_photometric(stored.sensors[0][k].total()),
                     b = to_photometric(free.sensors[0][k].total());
        std::printf("point %zu: stored %.5g, matrix-free %.5g (%+.2f%%)\n", k, a, b,
                    100 * (b - a) / a);
        EXPECT_NEAR(b, a, 0.01 * a) << "point " << k;
    }
}

// What is not built is refused, one line naming the key; the rest is checked.
TEST(Daylight, SkyKeysAreCheckedAndWhatIsNotBuiltIsRefused) {
    struct Case {
        const char* sky;
        const char* expect;
    };
    const Case cases[] = {
        {R"("sky": {"type": "cie-clear"})",
         "room.json: sky: type 'cie-clear' needs the sun's position: give \"date\""},
        {R"("sky": {"type": "cie-15:7", "date": "2026-06-21", "time": "12:00",
                    "diffuse_horizontal_lux": 20000})",
         "room.json: sky: type 'cie-15:7' needs the sun's position"},
        {R"("sky": {"type": "cie-15:16"})", "room.json: sky.type: 'cie-15:16' is not a sky"},
        {R"("sky": {"type": "cie-15:+3"})", "room.json: sky.type: 'cie-15:+3' is not a sky"},
        {R"("sky": {"type": "blue"})", "room.json: sky.type: 'blue' is not a sky"},
        {R"("site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
            "sky": {"type": "cie-clear", "date": "2026-06-21", "time": "23:00",
                    "diffuse_horizontal_lux": 20000})",
         "room.json: sky.time: the sun is below the horizon then"},
        {R"("sky": {"date": "2026-13-01", "time": "12:00", "diffuse_horizontal_lux": 1})",
         "room.json: sky.date: '2026-13-01' is not a date"},
        {R"("sky": {"date": "2026-02-29", "time": "12:00", "diffuse_horizontal_lux": 1})",
         "room.json: sky.date: '2026-02-29': that month has no day 29"},
        {R"("sky": {"date": "2026-04-31", "time": "12:00", "diffuse_horizontal_lux": 1})",
         "room.json: sky.date: '2026-04-31': that month has no day 31"},
        {R"("sky": {"date": "2026-06-21", "time": "12h", "diffuse_horizontal_lux": 1})",
         "room.json: sky.time: '12h' is not a time"},
        {R"("sky": {"date": "2026-06-21"})", "room.json: sky: \"date\" without \"time\""},
        {R"("sky": {"ground_reflectance": 1})",
         "room.json: sky.ground_reflectance: 1 is out of range"},
        {R"("sky": {"direct_normal_lux": 5000})",
         "room.json: sky.direct_normal_lux: the sun's beam needs the sun's position"},
        {R"("sky": {"direct_normal_lux": 200000})",
         "room.json: sky.direct_normal_lux: 200000 is out of range"},
        {R"("sky": {"date": "2026-06-21", "time": "12:00"})",
         "room.json: sky: the sky's brightness from its date and time needs the sun's position"},
        {R"("site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
            "sky": {"type": "cie-15:7", "date": "2026-06-21", "time": "12:00"})",
         "room.json: sky: type 'cie-15:7' has no brightness model for its date and time"},
        {R"("site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
            "sky": {"type": "cie-clear", "date": "2026-06-21", "time": "12:00",
                    "turbidity": 1})",
         "room.json: sky.turbidity: 1 is out of range"},
        {R"("site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
            "sky": {"date": "2026-06-21", "time": "12:00", "turbidity": 3})",
         "room.json: sky.turbidity: sets the clear sky's brightness from its date and time"},
        {R"("sky": {"diffuse_horizontal_lux": -5})",
         "sky.diffuse_horizontal_lux: -5 must be greater"},
        {R"("sky": {"turbidity": 3})",
         "room.json: sky.turbidity: sets the clear sky's brightness from its date and time"},
        {R"("sky": {"sun": 3})", "room.json: sky: unknown key \"sun\""},
        {R"("site": {"latitude": 95})", "room.json: site.latitude: 95 is out of range"},
    };
    for (const Case& c : cases) {
        std::string e;
        try {
            read_scene_text(std::string(R"({"radsim": 1, "materials": {"g": {"reflectance": 0.5}},
              "surfaces": [{"polygon": [[0,0,0],[1,0,0],[1,1,0]], "material": "g"}], )") +
                                c.sky + "}",
                            "room.json");
        } catch (const InputError& err) {
            e = err.what();
        }
        EXPECT_NE(e.find(c.expect), std::string::npos)
            << "got: " << e << "\nexpected: " << c.expect;
        EXPECT_EQ(e.find('\n'), std::string::npos);
    }
}

// Through the hierarchy (--mesh hierarchical) the sky and the sun light the
// nodes: the window room under both skies of
// ARoomLitThroughAWindowAgreesWithPathTracing, against 400,000 paths.
TEST(Daylight, TheHierarchyIsLitByTheSky) {
    const char* const skies[] = {
        R"("sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 10000, "ground_reflectance": 0.2})",
        R"("site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
      "sky": {"type": "cie-clear", "date": "2026-06-21", "time": "12:28", "diffuse_horizontal_lux": 15000,
              "direct_normal_lux": 60000})"};
    for (const char* sky : skies) {
        const Scene s = window_room(sky, "");
        RunResult r;
        RunOptions opt;
        opt.settings = s.settings;
        opt.settings.hierarchical = true;
        run_pipeline(s, opt, r);
        ASSERT_TRUE(r.hierarchical);
        std::printf("balance %.2g, sky landed %.5g W (sun %.5g W), %zu leaves, %zu split for it\n",
                    r.energy.rel_error, r.sky_shot.emitted, r.sky_shot.sun, r.hierarchy.leaves,
                    r.hierarchy.direct_refinements);
        EXPECT_LT(r.energy.rel_error, 0.01);
        EXPECT_NEAR(r.energy.emitted, r.sky_shot.emitted, 1e-9 * r.sky_shot.emitted);
        EXPECT_GT(r.energy.escaped_rays, 0.0);  // light reflected back out of the opening
        test::expect_path_traced(s, r, 400000, 11, 0.01);
    }
}

// The sky component under a roof opening (as CIE 171:2006's test case 5.9
// sets it): a black 4 x 4 x 3 m room whose roof has a 1 x 1 m hole over its
// centre; a floor point's illuminance is the overcast sky seen through the
// hole, E = integral over the hole of L(w) cos(theta_p) cos(theta_h) / r² dA,
// computed here by a 400 x 400 midpoint rule over the hole (independent of
// radsim's rays). Points under the centre, under an edge and in a corner, at
// default settings (the gather's target: 0.3% standard error).
TEST(Daylight, TheSkyComponentUnderARoofOpeningIsTheSkysIntegral) {
    // Black (CIE 171's 5.9: the whole reading is the sky component), and grey
    // (the reading gains the reflected light; the sky component stays).
    for (const char* rho : {"0", "0.5"}) {
        const Scene s = read_scene_text(std::string(R"({"radsim": 1, "name": "roof-opening",
      "materials": {"black": {"reflectance": )") +
                                            rho + R"(}},
      "surfaces": [)" + std::string(test::kRoofOpeningRoom) +
                                            R"(],
      "sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 10000},
      "sensors": [{"name": "p", "points": [[2, 2, 0, 0, 0, 1], [2.5, 2, 0.8, 0, 0, 1],
                                           [0.3, 0.3, 0, 0, 0, 1]]}],
      "settings": {"max_patch_area": 0.25}})",
                                        "roof.json");
        RunResult r;
        solve(s, r);
        const Sky sky(*s.sky);
        for (size_t k = 0; k < s.sensor_sets[0].points.size(); ++k) {
            const Vec3 x = s.sensor_sets[0].points[k].position;
            const int n = 400;
            double e = 0;
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    const Vec3 q{1.5 + (i + 0.5) / n, 1.5 + (j + 0.5) / n, 3.0};
                    const Vec3 d = q - x;
                    const double r2 = dot(d, d), c = d.z / std::sqrt(r2);  // both cosines
                    e += to_photometric(sky.radiance(d)) * c * c / r2 / (n * n);
                }
            const double got = to_photometric(r.sensors[0][k].total()),
                         sc = to_photometric(r.sensors[0][k].sky);
            std::printf(
                "reflectance %s, point %zu: %.5g lx, sky component %.5g lx, the "
                "integral %.5g lx (%+.2f%%)\n",
                rho, k, got, sc, e, 100 * (sc - e) / e);
            EXPECT_NEAR(sc, e, 0.01 * e) << "point " << k;
            if (rho == std::string("0"))
                EXPECT_NEAR(got, e, 0.01 * e) << "point " << k;
            else
                EXPECT_GT(got, 1.05 * sc) << "point " << k;
        }
    }
}

// The sun's beam (direct_normal_lux): an open 10 m floor with a 1 m cube on
// it, under the overcast sky and a sun of 60,000 lx at Karlsruhe on a June
// afternoon. A point over the cube reads E_h + E_dn sin(altitude); the beam
// is direct light, E_dn cos(incidence) where the point sees the sun and 0
// in the cube's shadow; a wall facing the sun's azimuth takes E_dn
// cos(altitude). What the model takes of the beam is E_dn sin(altitude)
// times the floor's area: the cube's shadow falls on the floor, so every
// beam ray the cube takes the floor would have taken (the patches' first
// shot, by stratified shadow rays).
TEST(Daylight, TheSunsBeamLightsWhatSeesItAndNotWhatIsInShadow) {
    const Scene s = read_scene_text(R"({"radsim": 1, "name": "sun",
      "materials": {"ground": {"reflectance": 0.2}, "cube": {"reflectance": 0.5}},
      "surfaces": [{"polygon": [[0,0,0],[10,0,0],[10,10,0],[0,10,0]], "material": "ground"},
                   {"box": {"min": [5,5,0], "max": [6,6,1]}, "material": "cube"}],
      "site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
      "sky": {"type": "cie-overcast", "date": "2026-06-21", "time": "15:00",
              "diffuse_horizontal_lux": 10000, "direct_normal_lux": 60000,
              "ground_reflectance": 0.2},
      "sensors": [{"name": "p", "points": [[5.5, 5.5, 1.5, 0, 0, 1], [2, 2, 0.01, 0, 0, 1]]}],
      "settings": {"max_patch_area": 0.05}})",
                                    "sun.json");
    const SunPosition sun = s.sky->sun;
    const double alt = sun.altitude_deg * kPi / 180, az = sun.azimuth_deg * kPi / 180;
    const Vec3 to_sun{std::cos(alt) * std::sin(az), std::cos(alt) * std::cos(az), std::sin(alt)};
    std::printf("sun: altitude %.2f, azimuth %.2f\n", sun.altitude_deg, sun.azimuth_deg);
    ASSERT_GT(sun.altitude_deg, 30);
    // A floor point in the cube's shadow, 0.2 m beyond its foot away from the sun;
    // a wall point beside the cube facing the sun's azimuth horizontally.
    const Vec3 shade = Vec3(5.5, 5.5, 0.01) -
                       Vec3(to_sun.x, to_sun.y, 0) / length(Vec3(to_sun.x, to_sun.y, 0)) * 0.7;
    const Vec3 facing = Vec3(to_sun.x, to_sun.y, 0) / length(Vec3(to_sun.x, to_sun.y, 0));
    Scene t = s;
    t.sensor_sets[0].points.push_back({shade, {0, 0, 1}});
    t.sensor_sets[0].points.push_back({Vec3(2, 8, 1), facing});
    RunResult r;
    solve(t, r);
    const double e_dn = 60000, e_h = 10000;
    auto direct = [&](size_t k) { return to_photometric(r.sensors[0][k].direct); };
    auto total = [&](size_t k) { return to_photometric(r.sensors[0][k].total()); };
    std::printf(
        "over the cube %.6g lx, open floor %.6g (direct %.6g), in the shadow %.6g "
        "(direct %.6g), facing the sun %.6g (direct %.6g)\n",
        total(0), total(1), direct(1), total(2), direct(2), total(3), direct(3));
    EXPECT_NEAR(total(0), e_h + e_dn * std::sin(alt), 0.003 * (e_h + e_dn * std::sin(alt)));
    EXPECT_NEAR(direct(1), e_dn * std::sin(alt), 1e-9 * e_dn);
    EXPECT_EQ(direct(2), 0.0);
    EXPECT_NEAR(direct(3), e_dn * std::cos(alt), 1e-9 * e_dn);
    // The shadow's light is the sky and what the floor and cube reflect.
    EXPECT_GT(total(2), 0.5 * e_h);
    EXPECT_LT(total(2), e_h);
    const double landed = e_dn / kLuminousEfficacy * std::sin(alt) * 100;
    std::printf("the beam on the model %.6g W, E_dn sin(alt) A_floor %.6g W (%+.3f%%)\n",
                r.sky_shot.sun, landed, 100 * (r.sky_shot.sun - landed) / landed);
    EXPECT_NEAR(r.sky_shot.sun, landed, 0.002 * landed);
    EXPECT_LT(r.energy.rel_error, 1e-6);
}

// The windowed room of the path-tracing test above with its opening glazed,
// under the CIE clear sky and the sun's beam at noon in June (the sun in
// front of the window, high): the sunlit patch on the floor lights the room.
// Points in the beam and out of it against path tracing. (The sunspot's
// reflections as a radiosity solve read the same with the spot replaced by
// an emitting floor patch, which path tracing confirms within 0.25%.) The
// sensors gather at their default: the ceiling over the sunspot is a small
// bright region the first round can miss, whose edge strata the gather
// finds by their neighbours (StratifiedGather::spreads). Measured at the
// back of the room over seeds 1-8 at the file's defaults: 777.7-782.8 lx,
// within the bounds radsim gives (3.4-10 lx).
TEST(Daylight, SunThroughAGlazedWindowAgreesWithPathTracing) {
    const Scene s = read_scene_text(R"({"radsim": 1, "name": "sun-window",
      "materials": {"grey": {"reflectance": 0.5}, "floor": {"reflectance": 0.3},
                    "glass": {"reflectance": 0.08, "transmittance": 0.88}},
      "surfaces": [)" + std::string(test::kWindowRoom) +
                                        R"(,
        {"polygon": [[1,0,0.9],[1,0,2.1],[3,0,2.1],[3,0,0.9]], "material": "glass"}],
      "site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
      "sky": {"type": "cie-clear", "date": "2026-06-21", "time": "12:28",
              "diffuse_horizontal_lux": 15000, "direct_normal_lux": 70000},
      "sensors": [{"name": "p", "points": [[2, 0.3, 0.8, 0, 0, 1], [2, 1.5, 0.8, 0, 0, 1],
                                           [2, 3.5, 0.8, 0, 0, 1], [0.01, 2, 1.5, 1, 0, 0]]}],
      "settings": {"max_patch_area": 0.05}})",
                                    "sun-window.json");
    RunResult r;
    solve(s, r);
    EXPECT_LT(r.energy.rel_error, 1e-6);
    EXPECT_GT(r.sky_shot.sun, 0.0);
    EXPECT_GT(to_photometric(r.sensors[0][0].direct), 40000.0);  // in the beam
    EXPECT_EQ(to_photometric(r.sensors[0][1].direct), 0.0);      // beside it
    // A million paths: the sunspot is found only by paths that land on it,
    // and 200,000 of them still stray by 3 of their standard errors.
    test::expect_path_traced(s, r, 1000000, 31, 0.0075);
}
