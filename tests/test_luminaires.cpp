// Luminaires as point sources through the whole pipeline, against exact
// answers: the inverse-square cosine law at sensors, the solid angle of a
// square for the flux it takes, E_total = Phi / (1 - rho) in a closed room,
// and the scene keys of interface.md ("Additions: Luminaires").
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "pipeline/pipeline.h"
#include "solvers/views/path_tracer.h"
#include "test_util.h"

using namespace radsim;

namespace {

std::string room(const std::string& luminaires, const std::string& extra = "") {
    return R"({"radsim": 1, "name": "lit-room",
      "materials": {"grey": {"reflectance": 0.5}},
      "surfaces": [{"box": {"min": [0, 0, 0], "max": [4, 4, 3]}, "material": "grey", "faces": "inward"}],
      "sensors": [{"name": "probes", "points": [[2, 2, 0.5, 0, 0, 1], [1, 3, 0.8, 0, 0, 1], [2, 2, 2.5, 1, 0, 0]]}],
      "luminaires": )" +
           luminaires + extra + R"(,
      "settings": {"max_patch_area": 0.25}})";
}

void solve(const Scene& s, RunResult& r) {
    RunOptions opt;
    opt.settings = s.settings;
    run_pipeline(s, opt, r);
}

double lux(const Rgb& e) { return to_photometric(e); }

// The closed room's two luminaires of the matrix-free and hierarchy tests:
// the 10,000 lm bulb at the centre and a spot near a corner.
const char* const kBulbAndSpot = R"([{"point": {"lumens": 10000}, "position": [2, 2, 2]},
                 {"spot": {"intensity_cd": 800, "cone_deg": 30, "falloff_deg": 5},
                  "position": [1, 1, 2.9], "aim": [0, 0, -1]}])";

// A closed grey room's balance and total: sum A H = Phi / (1 - 0.5) within
// `rel` of it, H with the luminaires' direct part; the point under the
// 10,000 lm bulb reads I / h² of direct light; and every sensor of `b`
// within 1% of `a`'s (named `na`, `nb`).
void expect_closed_room(const RunResult& a, const RunResult& b, const char* na, const char* nb,
                        double watts, double rel) {
    double sum = 0;
    for (size_t i = 0; i < b.mesh.size(); ++i)
        sum += b.mesh.area[i] * b.solution.irradiance[i].sum() / 3;
    std::printf("sum A H %.5g W against Phi / (1 - rho) %.5g W (%+.2f%%)\n", sum, 2 * watts,
                100 * (sum - 2 * watts) / (2 * watts));
    EXPECT_NEAR(sum, watts / (1 - 0.5), rel * watts / 0.5);
    const double cd = 10000 / (4 * kPi);
    EXPECT_NEAR(lux(b.sensors[0][0].direct), cd / (1.5 * 1.5), 1e-9 * cd);
    for (size_t k = 0; k < a.sensors[0].size(); ++k) {
        const double x = lux(a.sensors[0][k].total()), y = lux(b.sensors[0][k].total());
        std::printf("point %zu: %s %.5g, %s %.5g (%+.2f%%)\n", k, na, x, nb, y, 100 * (y - x) / x);
        EXPECT_NEAR(y, x, 0.01 * x) << "point " << k;
    }
}

}  // namespace

// An isotropic point of 10,000 lm at (2, 2, 2): a sensor 1.5 m below reads
// I / h^2 of direct light, one beside it I cos / r^2, one facing away none
// that the point gives it; the balance closes with the luminaire's flux.
TEST(Luminaires, APointLightFollowsTheInverseSquareCosineLaw) {
    const Scene s = read_scene_text(
        room(R"([{"point": {"lumens": 10000}, "position": [2, 2, 2], "name": "bulb"}])"),
        "room.json");
    ASSERT_EQ(s.luminaires.size(), 1u);
    EXPECT_NEAR(s.luminaires[0].lumens(), 10000, 1e-9);
    RunResult r;
    solve(s, r);
    const double cd = 10000 / (4 * kPi);
    const auto& pr = r.sensors[0];
    EXPECT_NEAR(lux(pr[0].direct), cd / (1.5 * 1.5), 1e-9 * cd);
    const Vec3 d = Vec3(2, 2, 2) - Vec3(1, 3, 0.8);
    EXPECT_NEAR(lux(pr[1].direct), cd * d.z / std::pow(length(d), 3), 1e-9 * cd);
    // Facing +x at (2, 2, 2.5): the point is straight below, at 90 degrees: nothing.
    EXPECT_NEAR(lux(pr[2].direct), 0, 1e-9);
    const double watts = 10000 / kLuminousEfficacy;
    EXPECT_NEAR(r.energy.emitted, watts, 1e-9 * watts);
    EXPECT_LT(r.energy.rel_error, 1e-5);
    EXPECT_EQ(r.energy.escaped, 0.0);
    EXPECT_EQ(r.luminaires.escaped_rays, 0.0);
    // A closed grey room: sum A H = Phi / (1 - rho), H with the luminaire's direct part.
    double sum = 0, area = 0;
    for (size_t i = 0; i < r.mesh.size(); ++i) {
        sum += r.mesh.area[i] * r.solution.irradiance[i].sum() / 3;
        area += r.mesh.area[i];
    }
    EXPECT_NEAR(sum, watts / (1 - 0.5), 2e-3 * watts / 0.5);
    // The first shot takes the whole flux, less only what the quadrature's
    // excess over it was bounded by.
    EXPECT_NEAR(r.luminaires.front, watts, 1e-9 * watts);
    EXPECT_LT(r.luminaires.excess, 1e-2 * watts);
}

// Without the stored matrix (--matrix-free, or a matrix over the memory
// limit) the luminaires' first shot starts the shooting: in the closed grey
// room the balance closes with their flux, sum A H = Phi / (1 - rho) holds,
// the direct light is the inverse-square law's and the total agrees with the
// stored matrix's solve.
TEST(Luminaires, WithoutTheStoredMatrixTheFirstShotStartsTheShooting) {
    const Scene s = read_scene_text(room(kBulbAndSpot), "room.json");
    RunResult stored, free;
    solve(s, stored);
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.matrix_free = true;
    run_pipeline(s, opt, free);
    ASSERT_TRUE(free.matrix_free);
    const double watts =
        s.luminaires[0].lumens() / kLuminousEfficacy + s.luminaires[1].lumens() / kLuminousEfficacy;
    EXPECT_NEAR(free.energy.emitted, watts, 1e-9 * watts);
    EXPECT_LT(free.energy.rel_error, 1e-5);
    EXPECT_NEAR(free.energy.escaped, 0.0, 1e-9 * watts);
    expect_closed_room(stored, free, "stored", "matrix-free", watts, 2e-3);
}

// Adaptive subdivision (--refine) shoots again on the finer patches. The
// grey room is halved by a pane of diffusing glazing whose reflectance and
// transmittance sum to the walls' 0.5, so that every surface still sends on
// half of what reaches it and sum A H = Phi / (1 - 0.5) holds exactly, with
// the lamp on one side only; the direct light stays the inverse-square law's.
TEST(Luminaires, RefinedPatchesTakeTheirOwnFirstShot) {
    std::string text = room(R"([{"point": {"lumens": 10000}, "position": [2, 2, 2]}])");
    const std::string surfaces = R"("material": "grey", "faces": "inward"}])";
    const size_t at = text.find(surfaces);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, surfaces.size(), R"("material": "grey", "faces": "inward"},
        {"polygon": [[0,3.5,0],[4,3.5,0],[4,3.5,3],[0,3.5,3]], "material": "pane"}])");
    const std::string grey = R"("grey": {"reflectance": 0.5})";
    text.replace(
        text.find(grey), grey.size(),
        grey + R"(, "pane": {"reflectance": 0.2, "transmittance": 0.3, "glazing": "diffuse"})");
    const Scene s = read_scene_text(text, "room.json");
    RunResult plain, refined;
    solve(s, plain);
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.refine_passes = 1;
    run_pipeline(s, opt, refined);
    ASSERT_EQ(refined.refine_stats.size(), 1u);
    EXPECT_GT(refined.mesh.size(), plain.mesh.size());
    ASSERT_EQ(refined.luminaires.irradiance.size(), refined.mesh.size());
    ASSERT_EQ(refined.mesh.diffuse_transmittance.size(), refined.mesh.size());
    const double watts = 10000 / kLuminousEfficacy;
    for (const RunResult* r : {&plain, &refined}) {
        EXPECT_NEAR(r->energy.emitted, watts, 1e-9 * watts);
        EXPECT_LT(r->energy.rel_error, 1e-5);
        EXPECT_NEAR(r->energy.escaped, 0.0, 1e-9 * watts);
        EXPECT_GT(r->energy.diffused, 0.0);
        double sum = 0;
        for (size_t i = 0; i < r->mesh.size(); ++i)
            sum += r->mesh.area[i] * r->solution.irradiance[i].sum() / 3;
        EXPECT_NEAR(sum, watts / (1 - 0.5), 2e-3 * watts / 0.5);
        const double cd = 10000 / (4 * kPi);
        EXPECT_NEAR(lux(r->sensors[0][0].direct), cd / (1.5 * 1.5), 1e-9 * cd);
    }
    for (size_t k = 0; k < plain.sensors[0].size(); ++k) {
        const double a = lux(plain.sensors[0][k].total()), b = lux(refined.sensors[0][k].total());
        std::printf("point %zu: plain %.5g, refined %.5g (%+.2f%%)\n", k, a, b, 100 * (b - a) / a);
        EXPECT_NEAR(b, a, 0.01 * a) << "point " << k;
    }
}

// A square floor 2 m wide, 1 m under a point, nothing else: it takes I times
// its solid angle, 4 asin(a b / sqrt((a^2 + 4h^2)(b^2 + 4h^2))), and the rest
// escapes, as the first shot's quadrature and its rays both say.
TEST(Luminaires, AnOpenFloorTakesItsSolidAngleOfTheFlux) {
    const Scene s = read_scene_text(R"({"radsim": 1,
      "materials": {"grey": {"reflectance": 0.4}},
      "surfaces": [{"polygon": [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], "material": "grey"}],
      "luminaires": [{"point": {"intensity_cd": 1000}, "position": [0, 0, 1]}],
      "settings": {"max_patch_area": 0.02}})",
                                    "floor.json");
    RunResult r;
    solve(s, r);
    const double a = 2, h = 1;
    const double omega = 4 * std::asin(a * a / (a * a + 4 * h * h));
    const double cd_w = 1000 / kLuminousEfficacy;
    EXPECT_NEAR(r.luminaires.emitted, 4 * kPi * cd_w, 1e-9);
    EXPECT_NEAR(r.luminaires.front, omega * cd_w, 1e-3 * omega * cd_w);
    EXPECT_NEAR(r.luminaires.escaped, (4 * kPi - omega) * cd_w, 1e-3 * 4 * kPi * cd_w);
    // 65,536 rays: the escaped fraction's standard error is below 0.2%.
    EXPECT_NEAR(r.luminaires.escaped_rays, (4 * kPi - omega) * cd_w, 6e-3 * 4 * kPi * cd_w);
    EXPECT_EQ(r.luminaires.back, 0.0);  // the floor's back sees nothing: the point is above
    // What the floor reflects escapes too; the balance closes.
    EXPECT_LT(r.energy.rel_error, 1e-5);
    EXPECT_NEAR(r.energy.escaped, r.energy.emitted - r.energy.absorbed, 1e-6 * r.energy.emitted);
}

// A spot aimed at a wall: full intensity inside half its cone, none past
// the falloff; dimming and the maintenance factor scale it.
TEST(Luminaires, ASpotAimedAtAWallLightsItsConeOnly) {
    const Scene s =
        read_scene_text(room(R"([{"spot": {"intensity_cd": 800, "cone_deg": 30, "falloff_deg": 5},
                  "position": [2, 2, 2.5], "aim": [1, 0, 0], "dimming": 0.5}])",
                             R"(, "maintenance_factor": 0.8)"),
                        "room.json");
    ASSERT_EQ(s.luminaires.size(), 1u);
    const Luminaire& l = s.luminaires[0];
    EXPECT_NEAR(l.candela({1, 0, 0}), 800 * 0.5 * 0.8, 1e-9);
    EXPECT_NEAR(l.candela(normalize(Vec3(1, std::tan(14 * kPi / 180), 0))), 320, 1e-9);
    EXPECT_EQ(l.candela(normalize(Vec3(1, std::tan(21 * kPi / 180), 0))), 0);
    EXPECT_EQ(l.candela({-1, 0, 0}), 0);
    // Its flux: 2 pi I (1 - cos 15 deg) and the falloff's ring, by the web's own integral.
    const double core = 2 * kPi * 320 * (1 - std::cos(15 * kPi / 180));
    EXPECT_GT(l.lumens(), core);
    EXPECT_LT(l.lumens(), 2 * kPi * 320 * (1 - std::cos(20 * kPi / 180)));
    EXPECT_DOUBLE_EQ(s.maintenance_factor, 0.8);
}

// An IES downlight (tests/data/photometry/downlight.ies) aimed down and
// turned: a sensor straight below reads the nadir candela / h^2; one along
// the turned C0 plane reads that plane's intensity.
TEST(Luminaires, AnIesDownlightIsPlacedAimedAndTurned) {
    const std::string dir = test::source_path("tests/data/photometry/");
    const Scene s = read_scene_text(
        room(R"([{"file": "downlight.ies", "position": [2, 2, 2.9], "rotate_deg": 90}])"),
        dir + "room.json");
    ASSERT_EQ(s.luminaires.size(), 1u);
    const Luminaire& l = s.luminaires[0];
    // rotate_deg 90: C0 along the scene's +y, C90 along -x.
    EXPECT_NEAR(l.x.y, 1, 1e-12);
    EXPECT_NEAR(l.y.x, -1, 1e-12);
    const PhotometricWeb& w = *l.web;
    EXPECT_NEAR(l.candela({0, 0, -1}), w.intensity_at(0, 0), 1e-12);
    const Vec3 c0 = normalize(Vec3(0, std::sin(0.6), -std::cos(0.6)));
    EXPECT_NEAR(l.candela(c0), w.intensity_at(0, 0.6 * 180 / kPi), 1e-9);
    const Vec3 c90 = normalize(Vec3(-std::sin(0.6), 0, -std::cos(0.6)));
    EXPECT_NEAR(l.candela(c90), w.intensity_at(90, 0.6 * 180 / kPi), 1e-9);
    RunResult r;
    solve(s, r);
    EXPECT_NEAR(lux(r.sensors[0][0].direct), w.intensity_at(0, 0) / (2.4 * 2.4),
                1e-9 * w.intensity_at(0, 0));
    EXPECT_LT(r.energy.rel_error, 1e-5);
}

// Every bad key is a one-line error naming the file and the JSON path.
TEST(Luminaires, BadLuminairesAreInputErrorsWithTheirPath) {
    struct Case {
        std::string lum, extra, expect;
    };
    const std::vector<Case> cases = {
        {R"([{"position": [1, 1, 1]}])", "", "room.json: luminaires[0]: needs exactly one of"},
        {R"([{"point": {"lumens": 5}}])", "", "room.json: luminaires[0]: missing \"position\""},
        {R"([{"point": {"lumens": -5}, "position": [1, 1, 1]}])", "",
         "room.json: luminaires[0].point.lumens: -5 is out of range"},
        {R"([{"point": {"lumens": 5, "intensity_cd": 1}, "position": [1, 1, 1]}])", "",
         "luminaires[0].point: give exactly one"},
        {R"([{"point": {"lumens": 5}, "position": [1, 1, 1], "aim": [0, 0, 0]}])", "",
         "luminaires[0].aim: must not be zero"},
        {R"([{"point": {"lumens": 5}, "position": [1, 1, 1], "c0": [0, 0, 1]}])", "",
         "luminaires[0].c0: lies along the aim"},
        {R"([{"spot": {"lumens": 5, "cone_deg": 0}, "position": [1, 1, 1]}])", "",
         "luminaires[0].spot.cone_deg: must be greater than 0"},
        {R"([{"file": "none.ies", "position": [1, 1, 1]}])", "",
         "none.ies: cannot open the IES file (room.json: luminaires[0].file)"},
        {R"([{"file": "lamp.xyz", "position": [1, 1, 1]}])", "",
         "lamp.xyz: not a photometric file"},
        {R"([{"point": {"lumens": 5}, "position": [1, 1, 1]}, {"point": {"lumens": 5}, "position": [2, 1, 1], "name": "L1"}])",
         "", "luminaires[1]: luminaire 'L1' is defined twice"},
        {R"([])", R"(, "maintenance_factor": 1.5)",
         "room.json: maintenance_factor: 1.5 is out of range"},
        {R"({})", "", "room.json: luminaires: must be an array"},
    };
    for (const Case& c : cases) {
        std::string e;
        try {
            read_scene_text(room(c.lum, c.extra), "room.json");
        } catch (const InputError& err) {
            e = err.what();
        }
        EXPECT_NE(e.find(c.expect), std::string::npos)
            << "got: " << e << "\nexpected: " << c.expect;
        EXPECT_EQ(e.find('\n'), std::string::npos);
    }
}

// Lumens on an emitting material: white light of lumens / 179 W.
TEST(Luminaires, AMaterialsLumensAreItsFluxInWatts) {
    const Scene s = read_scene_text(R"({"radsim": 1,
      "materials": {"lamp": {"emission": {"lumens": 3000}}},
      "surfaces": [{"polygon": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], "material": "lamp"}]})",
                                    "lamp.json");
    EXPECT_NEAR(s.materials[0].exitance.g, 3000 / kLuminousEfficacy, 1e-9);
}

// Through the hierarchy (--mesh hierarchical) the luminaires light the
// nodes: in the closed grey room the first shot takes their flux, the
// balance closes with it, sum A H = Phi / (1 - rho) holds to the
// hierarchy's tolerance (1%), the direct light at the sensors is the
// inverse-square law's and the totals agree with the uniform mesh's solve
// within the tolerance.
TEST(Luminaires, TheHierarchyTakesTheirFirstShot) {
    const Scene s = read_scene_text(room(kBulbAndSpot), "room.json");
    // Both at their default patch sizes, not the scene's coarse 0.25 m².
    RunResult uniform, h;
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.max_patch_area_given = false;
    run_pipeline(s, opt, uniform);
    opt.settings.hierarchical = true;
    run_pipeline(s, opt, h);
    ASSERT_TRUE(h.hierarchical);
    const double watts =
        s.luminaires[0].lumens() / kLuminousEfficacy + s.luminaires[1].lumens() / kLuminousEfficacy;
    EXPECT_NEAR(h.energy.emitted, watts, 1e-9 * watts);
    EXPECT_NEAR(h.luminaires.front, watts, 1e-3 * watts);  // the nodes' quadrature
    EXPECT_EQ(h.luminaires.escaped_rays, 0.0);
    EXPECT_EQ(h.energy.escaped_rays, 0.0);
    EXPECT_LT(h.energy.rel_error, 0.01);
    expect_closed_room(uniform, h, "uniform", "hierarchical", watts, 0.01);
}

// The open floor of AnOpenFloorTakesItsSolidAngleOfTheFlux through the
// hierarchy: the leaves take the floor's solid angle of the flux and the
// rest escapes as the rays measure it; leaves are split for the point's
// light, which changes across the floor by a factor of 27, but none for a
// point 1 km up, whose light on it is even to 3 parts in a million.
TEST(Luminaires, TheHierarchyRefinesWhereTheirLightVaries) {
    auto floor = [](double h, double cd) {
        return read_scene_text(R"({"radsim": 1,
      "materials": {"grey": {"reflectance": 0.4}},
      "surfaces": [{"polygon": [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], "material": "grey"}],
      "luminaires": [{"point": {"intensity_cd": )" +
                                   std::to_string(cd) + R"(}, "position": [0, 0, )" +
                                   std::to_string(h) + "]}]}",
                               "floor.json");
    };
    auto run = [](const Scene& s, RunResult& r) {
        RunOptions opt;
        opt.settings = s.settings;
        opt.settings.hierarchical = true;
        run_pipeline(s, opt, r);
    };
    const Scene s = floor(1, 1000);
    RunResult r;
    run(s, r);
    const double a = 2, h = 1;
    const double omega = 4 * std::asin(a * a / (a * a + 4 * h * h));
    const double cd_w = 1000 / kLuminousEfficacy;
    EXPECT_NEAR(r.luminaires.emitted, 4 * kPi * cd_w, 1e-9 * 4 * kPi * cd_w);
    std::printf("front %.6g W against I omega %.6g W (%+.3f%%); %zu leaves, %zu split for it\n",
                r.luminaires.front, omega * cd_w,
                100 * (r.luminaires.front - omega * cd_w) / (omega * cd_w), r.hierarchy.leaves,
                r.hierarchy.direct_refinements);
    EXPECT_NEAR(r.luminaires.front, omega * cd_w, 1e-3 * omega * cd_w);
    EXPECT_NEAR(r.luminaires.escaped_rays, (4 * kPi - omega) * cd_w, 6e-3 * 4 * kPi * cd_w);
    EXPECT_GT(r.hierarchy.direct_refinements, 0u);
    EXPECT_LT(r.energy.rel_error, 0.01);
    RunResult far;
    run(floor(1000, 1e9), far);
    std::printf("1 km up: %zu leaves, %zu split for it\n", far.hierarchy.leaves,
                far.hierarchy.direct_refinements);
    EXPECT_EQ(far.hierarchy.direct_refinements, 0u);
    EXPECT_LT(far.hierarchy.leaves, r.hierarchy.leaves);
}

// The path tracer with the luminaires as its light (one chosen by flux at
// every vertex) is an estimator independent of the radiosity solution: in a
// grey room lit by a point and an IES downlight, the two agree at every
// sensor within the path tracer's error and the mesh's (0.25 m² patches).
TEST(Luminaires, ThePathTracerAgreesWithTheSolve) {
    const std::string dir = test::source_path("tests/data/photometry/");
    const Scene s = read_scene_text(room(R"([{"point": {"lumens": 3000}, "position": [1, 1, 2]},
                 {"file": "downlight.ies", "position": [3, 2.5, 2.9], "rotate_deg": 30}])"),
                                    dir + "room.json");
    RunResult r;
    solve(s, r);
    RenderOptions ro;
    ro.luminaires = r.point_lights.get();
    const SensorSet& set = s.sensor_sets[0];
    for (size_t k = 0; k < set.points.size(); ++k) {
        const SensorPoint& p = set.points[k];
        double var = 0;
        const int n = 40000;
        const double y = luminance_y(
            path_traced_irradiance(*r.geometry, p.position, p.normal, n, 7 + k, ro, nullptr, &var));
        const double se = std::sqrt(var / n), got = luminance_y(r.sensors[0][k].total());
        std::printf("point %zu: solve %.5g, path %.5g +- %.2g (%.2f%%)\n", k, got, y, se,
                    100 * (got - y) / y);
        EXPECT_NEAR(got, y, 4 * se + 0.01 * y) << "point " << k;
    }
}

// A Lambertian panel 0.6 m square (I = I0 cos g from its opening): 0.3 m
// under its centre the illuminance is pi L times the closed-form factor of
// the square (Howell's corner rectangle, four times), L = I0 / A, where a
// point source of the same web would read I0 / h^2, twice as much; far away
// it is the point.
TEST(Luminaires, NearItsOpeningALuminaireIsAnAreaSource) {
    Scene s;
    s.add_polygon(test::rect_z(-5, -5, 5, 5, -10, true, test::grey(s, "black", 0)));
    PatchMesh mesh = mesh_scene(s, MeshingOptions{});
    SceneGeometry geo(mesh);
    PhotometricWeb w;
    for (int g = 0; g <= 90; ++g) {
        w.vertical.push_back(g);
        w.candela.push_back(1000 * std::cos(g * kPi / 180));
    }
    w.horizontal = {0};
    w.width = w.length = 0.6;
    w.source = "panel";
    w.finish();
    Luminaire l;
    l.web = std::make_shared<PhotometricWeb>(w);
    l.position = {0, 0, 1};
    ASSERT_TRUE(luminaire_frame({0, 0, -1}, {}, 0, l));
    const PointLights lights({l}, geo);
    const double L = 1000 / 0.36;  // cd/m²
    const double h = 0.3, exact = kPi * L * 4 * test::howell_point_corner_rectangle(0.3, 0.3, h);
    const Vec3 at{0, 0, 1 - h}, up{0, 0, 1};
    const double near = lux(lights.irradiance(at, up, nullptr, nullptr));
    EXPECT_NEAR(near, exact, 2e-3 * exact);
    EXPECT_GT(1000 / (h * h), 1.9 * exact);  // what a point would have said
    // At 7 m (past ten sizes) the point law, which the area source approaches.
    const Vec3 far{0, 0, -6};
    EXPECT_NEAR(lux(lights.irradiance(far, up, nullptr, nullptr)), 1000 / 49.0, 1e-9);
    // Just inside ten sizes, still the closed form: 0.34% under the point's
    // I0 / h^2, the step the switch to the point law makes at ten sizes.
    const double exact_mid = kPi * L * 4 * test::howell_point_corner_rectangle(0.3, 0.3, 5.9);
    const Vec3 mid{0, 0, 1 - 5.9};
    EXPECT_NEAR(lux(lights.irradiance(mid, up, nullptr, nullptr)), exact_mid, 2e-4 * exact_mid);
    EXPECT_NEAR(exact_mid / (1000 / (5.9 * 5.9)), 1 - 0.0034, 1e-4);
}

// IES tilt data scales the output at the installed tilt (the aim's angle
// from straight down): tests/data/photometry/tilted.ies gives 1.0 at 0 and
// 0.7 at 90 degrees.
TEST(Luminaires, TiltDataScalesTheOutputAtTheInstalledTilt) {
    const std::string dir = test::source_path("tests/data/photometry/");
    const Scene s = read_scene_text(room(R"([
        {"file": "tilted.ies", "position": [1, 1, 2]},
        {"file": "tilted.ies", "position": [1, 1, 2], "aim": [1, 0, 0]},
        {"file": "tilted.ies", "position": [1, 1, 2], "aim": [1, 0, -1]}])"),
                                    dir + "room.json");
    ASSERT_EQ(s.luminaires.size(), 3u);
    EXPECT_DOUBLE_EQ(s.luminaires[0].scale, 1.0);
    EXPECT_NEAR(s.luminaires[1].scale, 0.7, 1e-12);
    EXPECT_NEAR(s.luminaires[2].scale, 0.85, 1e-12);
}

// "per_surface": each scene surface item and each OBJ group gets the whole
// flux; without it the flux is split among them by area, and a warning says
// so when they are separate pieces.
TEST(Luminaires, PerSurfaceFluxGivesEachSurfaceTheWholeFlux) {
    char tmpl[] = "/tmp/radsim-lum-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    const std::string dir = tmpl;
    // Two groups of two triangles each: two panels of 1 m² and 0.5 m².
    std::ofstream(dir + "/panels.obj") << "v 0 0 3\nv 1 0 3\nv 1 1 3\nv 0 1 3\n"
                                          "v 2 0 3\nv 3 0 3\nv 3 0.5 3\nv 2 0.5 3\n"
                                          "g a\nf 1 4 3\nf 1 3 2\ng b\nf 5 8 7\nf 5 7 6\n";
    auto scene = [&](bool per_surface) {
        return read_scene_text(std::string(R"({"radsim": 1,
          "materials": {"panel": {"emission": {"lumens": 1790)") +
                                   (per_surface ? R"(, "per_surface": true)" : "") + R"(}}},
          "surfaces": [{"obj": "panels.obj", "material": "panel"},
                       {"polygon": [[5, 0, 3], [5, 2, 3], [6, 2, 3], [6, 0, 3]], "material": "panel"}]})",
                               dir + "/scene.json");
    };
    auto emitted = [](const Scene& s) {  // W, grey
        double w = 0;
        for (const InputPolygon& p : s.polygons)
            w += polygon_area(p.vertices) * s.materials[size_t(p.material)].exitance.g;
        return w;
    };
    const Scene each = scene(true);
    EXPECT_EQ(each.materials.size(), 3u);  // panel, panel#2, panel#3
    EXPECT_NEAR(emitted(each), 3 * 1790 / kLuminousEfficacy, 1e-9);
    for (const std::string& w : each.warnings)
        EXPECT_EQ(w.find("per_surface"), std::string::npos) << w;
    const Scene shared = scene(false);
    EXPECT_EQ(shared.materials.size(), 1u);
    EXPECT_NEAR(emitted(shared), 1790 / kLuminousEfficacy, 1e-9);
    bool warned = false;
    for (const std::string& w : shared.warnings)
        warned = warned || w.find("shared by 3 separate surfaces") != std::string::npos;
    EXPECT_TRUE(warned);
    std::string e;
    try {
        read_scene_text(
            R"({"radsim": 1, "materials": {"m": {"emission": {"exitance": 1, "per_surface": true}}},
          "surfaces": [{"polygon": [[0, 0, 0], [1, 0, 0], [1, 1, 0]], "material": "m"}]})",
            "x.json");
    } catch (const InputError& err) {
        e = err.what();
    }
    EXPECT_NE(e.find("x.json: materials.m.emission.per_surface: is for a flux or lumens"),
              std::string::npos)
        << e;
    std::filesystem::remove_all(dir);
}

// An array: count [nu, nv] copies stepped by u and v, named NAME.1, NAME.2, ...
TEST(Luminaires, AnArrayPlacesCopiesOnAGrid) {
    const Scene s =
        read_scene_text(room(R"([{"point": {"lumens": 100}, "position": [1, 1, 2.9], "name": "row",
                  "array": {"count": [3, 2], "u": [1, 0, 0], "v": [0, 2, 0]}}])"),
                        "room.json");
    ASSERT_EQ(s.luminaires.size(), 6u);
    EXPECT_EQ(s.luminaires[4].name, "row.5");
    EXPECT_NEAR(length(s.luminaires[4].position - Vec3(2, 3, 2.9)), 0, 1e-12);
    std::string e;
    try {
        read_scene_text(
            room(
                R"([{"point": {"lumens": 1}, "position": [1, 1, 1], "array": {"count": [2, 1]}}])"),
            "room.json");
    } catch (const InputError& err) {
        e = err.what();
    }
    EXPECT_NE(e.find("room.json: luminaires[0].array: needs the step \"u\""), std::string::npos)
        << e;
}
