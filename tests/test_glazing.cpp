// Clear glazing (issue 18; core/glazing.h and the panes' crossing in every
// stage): the pane's angular transmittance against CIE 171:2006's clear-glass
// curve, the sky under a glazed roof opening against the sky's integral, a
// closed room divided by a glass partition and a glazed window against path
// tracing with their energy balances, and the material keys. Diffusing
// glazing: a closed box halved by a pane at E/(1 - rho), every solver; a lamp
// over a pane against a quadrature of what its other face sends on; a
// partition against path tracing.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/glazing.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "core/sky.h"
#include "daylight_rooms.h"
#include "path_reference.h"
#include "pipeline/pipeline.h"
#include "solvers/radiosity/radiosity_solver.h"
#include "solvers/views/path_tracer.h"
#include "test_util.h"

using namespace radsim;

namespace {

// A closed grey room divided at x = 2 by a clear glass partition, a ceiling
// lamp on one side.
const char* const kPartition = R"({"radsim": 1, "name": "partition",
      "materials": {"grey": {"reflectance": 0.5},
                    "glass": {"reflectance": 0.08, "transmittance": 0.85},
                    "lamp": {"emission": {"lumens": 3000}}},
      "surfaces": [
        {"polygon": [[0,0,0],[4,0,0],[4,4,0],[0,4,0]], "material": "grey"},
        {"polygon": [[0,0,3],[0,4,3],[4,4,3],[4,0,3]], "material": "grey"},
        {"polygon": [[0,4,0],[4,4,0],[4,4,3],[0,4,3]], "material": "grey"},
        {"polygon": [[0,0,0],[0,4,0],[0,4,3],[0,0,3]], "material": "grey"},
        {"polygon": [[4,0,0],[4,0,3],[4,4,3],[4,4,0]], "material": "grey"},
        {"polygon": [[0,0,0],[0,0,3],[4,0,3],[4,0,0]], "material": "grey"},
        {"polygon": [[2,0,0],[2,4,0],[2,4,3],[2,0,3]], "material": "glass"},
        {"polygon": [[0.5,1.5,2.99],[0.5,2.5,2.99],[1.5,2.5,2.99],[1.5,1.5,2.99]], "material": "lamp"}],
      "sensors": [{"name": "p", "points": [[1, 2, 0.8, 0, 0, 1], [3, 2, 0.8, 0, 0, 1],
                                           [3.99, 2, 1.5, -1, 0, 0]]}]})";

// kPartition's room with the partition of diffusing glazing (opal glass).
const char* const kDiffusingPartition = R"({"radsim": 1, "name": "diffusing-partition",
      "materials": {"grey": {"reflectance": 0.5},
                    "opal": {"reflectance": 0.3, "transmittance": 0.45, "glazing": "diffuse"},
                    "lamp": {"emission": {"lumens": 3000}}},
      "surfaces": [
        {"box": {"min": [0,0,0], "max": [4,4,3]}, "material": "grey", "faces": "inward"},
        {"polygon": [[2,0,0],[2,4,0],[2,4,3],[2,0,3]], "material": "opal"},
        {"polygon": [[0.5,1.5,2.99],[0.5,2.5,2.99],[1.5,2.5,2.99],[1.5,1.5,2.99]], "material": "lamp"}],
      "sensors": [{"name": "p", "points": [[1, 2, 0.8, 0, 0, 1], [3, 2, 0.8, 0, 0, 1],
                                           [3.99, 2, 1.5, -1, 0, 0], [2.5, 1, 1.5, -1, 0, 0]]}]})";

// The grey room of test_daylight's window test with its 2 x 1.2 m opening
// glazed, under the overcast sky.
std::string glazed_window() {
    return R"({"radsim": 1, "name": "glazed-window",
      "materials": {"grey": {"reflectance": 0.5}, "floor": {"reflectance": 0.3},
                    "glass": {"reflectance": 0.08, "transmittance": 0.88, "glazing": "clear"}},
      "surfaces": [)" +
           std::string(test::kWindowRoom) +
           R"(,
        {"polygon": [[1,0,0.9],[1,0,2.1],[3,0,2.1],[3,0,0.9]], "material": "glass"}],
      "sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 10000, "ground_reflectance": 0.2},
      "sensors": [{"name": "p", "points": [[2, 1, 0.8, 0, 0, 1], [2, 3.5, 0.8, 0, 0, 1],
                                           [0.01, 2, 1.5, 1, 0, 0]]}],
      "settings": {"max_patch_area": 0.1}})";
}

void solve(const Scene& s, RunResult& r) {
    RunOptions opt;
    opt.settings = s.settings;
    run_pipeline(s, opt, r);
}

// The directional transmittance of 6 mm clear float glass that CIE 171:2006
// uses for its glazed test case (5.10), after Tregenza & Sharples,
// "Daylighting algorithms" (1993), algorithm 2.34; c = cos θ. 0.8788 at
// normal incidence.
double cie171_clear_glass(double c) {
    return -0.028378 +
           c * (3.156075 + c * (-3.058376 + c * (-1.428919 + c * (4.014235 + c * -1.775827))));
}

}  // namespace

// The slab of index 1.52 meets its normal transmittance exactly, falls to 0
// at grazing incidence without rising on the way, and follows CIE 171's
// clear-glass curve (an independent fit to measured glass) to within 0.006
// from 0 to 80 degrees; the hemispherical transmittance of the 0.88 pane is
// the curve's cosine-weighted mean.
TEST(Glazing, ClearGlassFollowsFresnelAndCie171sGlassCurve) {
    for (double tau : {0.05, 0.5, 0.8788, 0.918, 0.95})
        EXPECT_NEAR(clear_glass_transmittance(tau, 1.0), tau, 1e-12) << tau;
    EXPECT_EQ(clear_glass_transmittance(0.88, 0.0), 0.0);
    EXPECT_EQ(clear_glass_transmittance(0.0, 0.5), 0.0);
    double prev = 1, worst = 0;
    for (int deg = 0; deg <= 90; ++deg) {
        const double c = std::cos(deg * kPi / 180);
        const double t = clear_glass_transmittance(0.8788, c);
        EXPECT_LE(t, prev + 1e-12) << deg;
        prev = t;
        if (deg <= 80) worst = std::max(worst, std::fabs(t - cie171_clear_glass(c)));
    }
    std::printf("clear glass 0.8788 against CIE 171's curve, 0-80 deg: worst %.4f\n", worst);
    EXPECT_LT(worst, 0.006);
    // Either side: the pane is symmetric.
    EXPECT_EQ(clear_glass_transmittance(0.7, -0.3), clear_glass_transmittance(0.7, 0.3));
    // 2 ∫ τ cos sin dθ by a 20,000-step midpoint rule in θ (the function
    // integrates in cos² θ).
    double h = 0;
    for (int k = 0; k < 20000; ++k) {
        const double th = (k + 0.5) / 20000 * kPi / 2;
        h += 2 * clear_glass_transmittance(0.88, std::cos(th)) * std::cos(th) * std::sin(th) *
             (kPi / 2 / 20000);
    }
    EXPECT_NEAR(clear_glass_hemispherical(0.88), h, 1e-5);
    std::printf("hemispherical transmittance of the 0.88 pane: %.4f\n", h);
}

// CIE 171:2006's test case 5.10: the black 4 x 4 x 3 m room of 5.9 whose 1 x
// 1 m roof opening is glazed with clear glass (normal transmittance 0.88,
// reflectance 0.08). A floor point's illuminance is the overcast sky seen
// through the pane, E = integral over it of L(w) τ(θ_h) cos θ_p cos θ_h / r²
// dA (a 400 x 400 midpoint rule here, with radsim's τ: the curve itself is
// the test above); it is printed against CIE's own curve too.
TEST(Glazing, TheSkyComponentUnderAGlazedRoofOpeningIsTheSkysIntegralThroughThePane) {
    const Scene s = read_scene_text(R"({"radsim": 1, "name": "glazed-roof",
      "materials": {"black": {"reflectance": 0},
                    "glass": {"reflectance": 0.08, "transmittance": 0.88, "glazing": "clear"}},
      "surfaces": [)" + std::string(test::kRoofOpeningRoom) +
                                        R"(,
        {"polygon": [[1.5,1.5,3],[1.5,2.5,3],[2.5,2.5,3],[2.5,1.5,3]], "material": "glass"}],
      "sky": {"type": "cie-overcast", "diffuse_horizontal_lux": 10000},
      "sensors": [{"name": "p", "points": [[2, 2, 0, 0, 0, 1], [2.5, 2, 0.8, 0, 0, 1],
                                           [0.3, 0.3, 0, 0, 0, 1]]}]})",
                                    "roof.json");
    RunResult r;
    solve(s, r);
    const Sky sky(*s.sky);
    for (size_t k = 0; k < s.sensor_sets[0].points.size(); ++k) {
        const Vec3 x = s.sensor_sets[0].points[k].position;
        const int n = 400;
        double e = 0, e_cie = 0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const Vec3 q{1.5 + (i + 0.5) / n, 1.5 + (j + 0.5) / n, 3.0};
                const Vec3 d = q - x;
                const double r2 = dot(d, d), c = d.z / std::sqrt(r2);  // both cosines
                const double l = to_photometric(sky.radiance(d)) * c * c / r2 / (n * n);
                e += l * clear_glass_transmittance(0.88, c);
                e_cie += l * cie171_clear_glass(c) * (0.88 / cie171_clear_glass(1));
            }
        const double got = to_photometric(r.sensors[0][k].total());
        std::printf(
            "point %zu: %.5g lx, the integral %.5g lx (%+.2f%%); with CIE's curve %.5g lx\n", k,
            got, e, 100 * (got - e) / e, e_cie);
        EXPECT_NEAR(got, e, 0.01 * e) << "point " << k;
        // All of it is the sky component, seen through the pane.
        EXPECT_NEAR(to_photometric(r.sensors[0][k].sky), got, 1e-9 * got) << "point " << k;
    }
    // The pane takes the sky's light first: what crosses it is not counted twice.
    EXPECT_GT(r.sky_shot.transmitted, 0.0);
    EXPECT_LT(r.energy.rel_error, 1e-6);
}

// A closed grey room divided at x = 2 by a clear glass partition, lit by a
// ceiling lamp on one side: the points on both sides against path tracing,
// nothing escapes, and the balance closes with the light that crossed the
// glass counted once.
TEST(Glazing, AGlassPartitionPassesTheLightItShouldAndTheBalanceCloses) {
    const Scene s = read_scene_text(kPartition, "partition.json");
    RunResult r;
    solve(s, r);
    EXPECT_LT(r.energy.rel_error, 1e-6);
    EXPECT_EQ(r.energy.escaped, 0.0);
    EXPECT_GT(r.energy.transmitted, 0.0);
    std::printf("emitted %.5g W, absorbed %.5g W, crossed the glass %.5g W\n", r.energy.emitted,
                r.energy.absorbed, r.energy.transmitted);
    // 0.6%: the mesh's own error here is 0.4% (0.02-0.40%); a direct pass
    // that let the lamp through the glass untouched read +0.8% and +1.45%.
    test::expect_path_traced(s, r, 200000, 11, 0.006);
}

// The grey room of test_daylight's window test with its 2 x 1.2 m opening
// glazed: under the overcast sky, against path tracing.
TEST(Glazing, AGlazedWindowAgreesWithPathTracing) {
    const Scene s = read_scene_text(glazed_window(), "window.json");
    RunResult r;
    solve(s, r);
    EXPECT_LT(r.energy.rel_error, 1e-6);
    EXPECT_GT(r.energy.escaped, 0.0);  // reflected back out through the glass
    EXPECT_GT(r.energy.transmitted, 0.0);
    test::expect_path_traced(s, r, 200000, 11, 0.015);  // as test_daylight's unglazed window
}

// Without the stored matrix (--matrix-free, or a matrix over the memory
// limit) the shots' rays cross clear glass by its transmittance and a
// diffusing pane sends its share on from its other face: the lamp-lit room
// with a glass partition and the glazed window under the overcast sky agree
// with the stored matrix's solve, the balance closes with what crossed the
// glass, and the closed box halved by a diffusing pane keeps its exact
// total, sum A B = sum A M / (1 - rho).
TEST(Glazing, WithoutTheStoredMatrixTheShotsCrossTheGlazing) {
    // Coarse patches: matrix-free shooting is slow (6,674 patches at the
    // partition's default, 23 s), and the comparison holds at any size.
    const std::string partition = [] {
        std::string p = kPartition;
        return p.replace(p.rfind('}'), 1, R"(, "settings": {"max_patch_area": 0.2}})");
    }();
    const std::string window = [] {
        std::string w = glazed_window();
        return w.replace(w.find("0.1}}"), 5, "0.2}}");
    }();
    const std::string halved = R"({"radsim": 1, "name": "halved",
      "materials": {"wall": {"reflectance": 0.5, "emission": {"exitance": 1}},
                    "pane": {"reflectance": 0.2, "transmittance": 0.3, "glazing": "diffuse",
                             "emission": {"exitance": 1}}},
      "surfaces": [{"box": {"min": [0,0,0], "max": [2,1,1]}, "material": "wall", "faces": "inward"},
                   {"polygon": [[1,0,0],[1,1,0],[1,1,1],[1,0,1]], "material": "pane"}],
      "sensors": [{"name": "p", "points": [[0.5, 0.5, 0.5, 0, 0, 1], [1.5, 0.5, 0.5, -1, 0, 0]]}],
      "settings": {"max_patch_area": 0.1}})";
    for (const std::string* text : {&partition, &window, &halved}) {
        const Scene s = read_scene_text(*text, "glazed.json");
        RunResult stored, free;
        solve(s, stored);
        RunOptions opt;
        opt.settings = s.settings;
        opt.settings.matrix_free = true;
        run_pipeline(s, opt, free);
        ASSERT_TRUE(free.matrix_free) << s.name;
        EXPECT_LT(free.energy.rel_error, 1e-5) << s.name;
        EXPECT_NEAR(free.energy.emitted, stored.energy.emitted, 1e-9 * stored.energy.emitted)
            << s.name;
        if (text == &halved) {
            EXPECT_GT(free.energy.diffused, 0.0);
            double ab = 0, a = 0;
            for (size_t i = 0; i < free.mesh.size(); ++i) {
                ab += free.mesh.area[i] * free.solution.radiosity[i].g;
                a += free.mesh.area[i];
            }
            EXPECT_NEAR(ab / a, 2.0, 1e-4) << "sum A B / sum A";
        } else {
            EXPECT_GT(free.energy.transmitted, 0.0) << s.name;
        }
        for (size_t k = 0; k < stored.sensors[0].size(); ++k) {
            const double x = to_photometric(stored.sensors[0][k].total()),
                         y = to_photometric(free.sensors[0][k].total());
            std::printf("%s, point %zu: stored %.5g, matrix-free %.5g (%+.2f%%)\n", s.name.c_str(),
                        k, x, y, 100 * (y - x) / x);
            EXPECT_NEAR(y, x, 0.01 * x) << s.name << ", point " << k;
        }
    }
}

// The keys: a pane that would create light, a transmittance without a
// number and a glazing without a transmittance are refused with one line
// naming the place; a hierarchical solve of a glazed scene (clear or
// diffusing) is refused rather than answered with opaque panes.
TEST(Glazing, MaterialKeysAreCheckedAndWhatIsNotBuiltIsRefused) {
    struct Case {
        const char* material;
        const char* expect;
    };
    const Case cases[] = {
        {R"({"reflectance": 0.2, "transmittance": 0.8})",
         "room.json: materials.g.transmittance: reflectance + transmittance is 1, not below 1"},
        {R"({"reflectance": [0.1, 0.1, 0.3], "transmittance": [0.5, 0.5, 0.7]})",
         "reflectance + transmittance is 1 in blue, not below 1"},
        {R"({"transmittance": 1})", "room.json: materials.g.transmittance: 1 is out of range"},
        {R"({"transmittance": "clear"})", "room.json: materials.g.transmittance: must be a number"},
        {R"({"reflectance": 0.6, "transmittance": 0.5, "glazing": "diffuse"})",
         "room.json: materials.g.transmittance: reflectance + transmittance is 1.1, not below 1"},
        {R"({"glazing": "diffuse"})", "room.json: materials.g.glazing: needs a transmittance"},
        {R"({"transmittance": 0.5, "glazing": "frosted"})",
         "room.json: materials.g.glazing: must be \"clear\" or \"diffuse\""},
        {R"({"glazing": "clear"})", "room.json: materials.g.glazing: needs a transmittance"},
    };
    for (const Case& c : cases) {
        std::string e;
        try {
            read_scene_text(
                std::string(R"({"radsim": 1, "materials": {"g": )") + c.material +
                    R"(}, "surfaces": [{"polygon": [[0,0,0],[1,0,0],[1,1,0]], "material": "g"}]})",
                "room.json");
        } catch (const InputError& err) {
            e = err.what();
        }
        EXPECT_NE(e.find(c.expect), std::string::npos)
            << "got: " << e << "\nexpected: " << c.expect;
        EXPECT_EQ(e.find('\n'), std::string::npos);
    }
    // A transmitting material is two-sided: a pane has two faces.
    const Scene s = read_scene_text(R"({"radsim": 1, "materials": {"g": {"transmittance": 0.8},
                                   "lamp": {"emission": {"flux": 1}}},
      "surfaces": [{"polygon": [[0,0,0],[1,0,0],[1,1,0]], "material": "g"},
                   {"polygon": [[0,0,1],[0,1,1],[1,0,1]], "material": "lamp"}]})",
                                    "room.json");
    EXPECT_TRUE(s.materials[0].two_sided);
    EXPECT_TRUE(s.glazed());
    EXPECT_FALSE(s.diffusing());
    const Scene diffusing = read_scene_text(
        R"({"radsim": 1, "materials": {"g": {"transmittance": 0.8, "glazing": "diffuse"}},
            "surfaces": [{"polygon": [[0,0,0],[1,0,0],[1,1,0]], "material": "g"}]})",
        "room.json");
    EXPECT_TRUE(diffusing.materials[0].two_sided);
    EXPECT_EQ(diffusing.materials[0].diffuse_transmittance.g, 0.8);
    EXPECT_TRUE(diffusing.materials[0].transmittance.is_zero());
    EXPECT_FALSE(diffusing.glazed());
    EXPECT_TRUE(diffusing.diffusing());
}

// A closed 2 x 1 x 1 m box halved at x = 1 by a pane of diffusing glazing,
// every surface emitting M = 1 W/m² (the pane from both faces), the walls of
// reflectance 0.5 and the pane of 0.2 reflectance and 0.3 diffuse
// transmittance: with rho + tau of the pane equal to the walls' rho, B =
// M / (1 - 0.5) = 2 everywhere exactly. Without the transmission the pane
// would read 1.4 and its neighbours less. Every solver, and the balance.
TEST(Glazing, AClosedBoxHalvedByADiffusingPaneIsAtMOverOneMinusRho) {
    const Scene s = read_scene_text(R"({"radsim": 1, "name": "halved",
      "materials": {"wall": {"reflectance": 0.5, "emission": {"exitance": 1}},
                    "pane": {"reflectance": 0.2, "transmittance": 0.3, "glazing": "diffuse",
                             "emission": {"exitance": 1}}},
      "surfaces": [{"box": {"min": [0,0,0], "max": [2,1,1]}, "material": "wall", "faces": "inward"},
                   {"polygon": [[1,0,0],[1,1,0],[1,1,1],[1,0,1]], "material": "pane"}],
      "settings": {"max_patch_area": 0.02}})",
                                    "halved.json");
    RunResult r;
    solve(s, r);
    ASSERT_TRUE(r.mesh.diffusing());
    for (SolverMethod method : {SolverMethod::Shooting, SolverMethod::Jacobi,
                                SolverMethod::GaussSeidel, SolverMethod::BiCGSTAB}) {
        SolveOptions so;
        so.method = method;
        so.tolerance = 1e-6;
        const RadiositySolution sol = solve_radiosity(r.mesh, r.ff, so);
        double worst = 0, pane = 0, pane_area = 0;
        for (size_t i = 0; i < r.mesh.size(); ++i) {
            worst = std::max(worst, std::fabs(sol.radiosity[i].g - 2.0));
            if (r.mesh.diffuses(i)) {
                pane += sol.radiosity[i].g * r.mesh.area[i];
                pane_area += r.mesh.area[i];
            }
        }
        std::printf("%s: pane %.6f W/m² (its patches' mean), worst patch off by %.2e\n",
                    solver_name(method), pane / pane_area, worst);
        EXPECT_TRUE(sol.converged) << solver_name(method);
        // The rows are Monte Carlo estimates: a closed box's sum is exact
        // (row_balance.cpp), each patch's B is off by its row's noise.
        EXPECT_NEAR(pane / pane_area, 2.0, 2e-3) << solver_name(method);
        EXPECT_LT(worst, 0.02) << solver_name(method);
        const EnergyBalance eb = energy_balance(r.mesh, r.ff, sol.radiosity, sol.irradiance);
        EXPECT_LT(eb.rel_error, 1e-5) << solver_name(method);
        EXPECT_GT(eb.diffused, 0.0);
    }
}

// An isotropic point luminaire of 1790 lm, 1 m over the centre of a 1 x 1 m
// pane of diffusing glazing (no reflectance, diffuse transmittance 0.5) that
// is 1 m over sensors facing up; nothing else. The pane's top takes
// H(x) = I h / d³ (I = 1790 / 4 pi cd), its underside sends on 0.5 H(x) as
// Lambertian radiosity, and the sensor reads the integral of that over the
// pane, E = integral 0.5 H(x) cos cos' / (pi r²) dA, here by a 400 x 400
// midpoint rule (independent of radsim's patches and rays). None of it is
// direct under the pane (it stops the lamp's rays).
TEST(Glazing, ALampOverADiffusingPaneLightsWhatIsBelowByTheQuadrature) {
    const Scene s = read_scene_text(R"({"radsim": 1, "name": "lamp-over-pane",
      "materials": {"pane": {"transmittance": 0.5, "glazing": "diffuse"}},
      "surfaces": [{"polygon": [[-0.5,-0.5,1],[0.5,-0.5,1],[0.5,0.5,1],[-0.5,0.5,1]],
                    "material": "pane"}],
      "luminaires": [{"point": {"lumens": 1790}, "position": [0, 0, 2]}],
      "sensors": [{"name": "p", "points": [[0,0,0,0,0,1], [0.4,0.2,0,0,0,1], [1.5,0,0,0,0,1]]}]})",
                                    "lamp.json");
    RunResult r;
    solve(s, r);
    const double intensity = 1790 / (4 * kPi);  // cd
    const Vec3 points[3] = {{0, 0, 0}, {0.4, 0.2, 0}, {1.5, 0, 0}};
    const int q = 400;
    for (int k = 0; k < 3; ++k) {
        double e = 0;
        for (int a = 0; a < q; ++a)
            for (int b = 0; b < q; ++b) {
                const Vec3 x{-0.5 + (a + 0.5) / q, -0.5 + (b + 0.5) / q, 1};
                const double d = length(x - Vec3(0, 0, 2));
                const double h = intensity / (d * d * d);  // lux on the pane's top, cos = 1/d
                const Vec3 v = x - points[k];
                const double r2 = length2(v), c = v.z / std::sqrt(r2);
                e += 0.5 * h * c * c / (kPi * r2) / (q * q);
            }
        // The third point, beside the pane's shadow, also takes the lamp's
        // I cos / d² directly (d = 2.5 m, cos = 0.8); its gather's 0.3% target
        // is of that total, 3% of the part through the pane.
        const double want_direct = k < 2 ? 0.0 : intensity * 0.8 / 6.25;
        const double direct = to_photometric(r.sensors[0][size_t(k)].direct);
        const double total = to_photometric(r.sensors[0][size_t(k)].total());
        std::printf(
            "point %d: %.6g lx through the pane, quadrature %.6g lx (%+.3f%%); "
            "direct %.6g lx\n",
            k, total - direct, e, 100 * (total - direct - e) / e, direct);
        EXPECT_NEAR(direct, want_direct, 1e-9 * intensity) << "point " << k;
        EXPECT_NEAR(total, e + want_direct, 0.01 * (e + want_direct)) << "point " << k;
    }
    // What the pane sent on is half of what landed on it; the rest escaped.
    EXPECT_NEAR(r.energy.diffused, 0.5 * r.luminaires.front, 1e-9 * r.luminaires.front);
    EXPECT_LT(r.energy.rel_error, 1e-6);
}

// The glass partition of the test above as diffusing glazing, lit from one
// side: the points on both sides against path tracing (whose paths cross the
// pane by its own lobe, path_tracer.cpp), nothing escapes, and the balance
// closes.
TEST(Glazing, ADiffusingPartitionAgreesWithPathTracing) {
    const Scene s = read_scene_text(kDiffusingPartition, "partition.json");
    RunResult r;
    solve(s, r);
    EXPECT_LT(r.energy.rel_error, 1e-6);
    EXPECT_EQ(r.energy.escaped, 0.0);
    EXPECT_GT(r.energy.diffused, 0.0);
    std::printf("emitted %.5g W, absorbed %.5g W, sent on through the pane %.5g W\n",
                r.energy.emitted, r.energy.absorbed, r.energy.diffused);
    test::expect_path_traced(s, r, 200000, 11, 0.01);
}

// Through the hierarchy (--mesh hierarchical): the links cross clear glass
// by its transmittance, diffusing panes send their share on from the other
// face, and the first shot (luminaires, sky, sun) crosses clear panes as the
// uniform mesh's does. The glass partition, the glazed window under the
// overcast sky, a diffusing partition and a lamp-lit room with a window of
// clear glass under a clear sky with sun, against path tracing; the
// balance closes to the hierarchy's tolerance with what crossed the glass.
TEST(Glazing, TheHierarchyCrossesTheGlazing) {
    const std::string sunlit = R"({"radsim": 1, "name": "sun-window",
      "materials": {"grey": {"reflectance": 0.5}, "floor": {"reflectance": 0.3},
                    "glass": {"reflectance": 0.08, "transmittance": 0.88}},
      "surfaces": [)" + std::string(test::kWindowRoom) +
                               R"(,
        {"polygon": [[1,0,0.9],[1,0,2.1],[3,0,2.1],[3,0,0.9]], "material": "glass"}],
      "luminaires": [{"point": {"lumens": 2000}, "position": [2, 3, 2.5]}],
      "site": {"latitude": 49, "longitude": 8.4, "timezone": 1},
      "sky": {"type": "cie-clear", "date": "2026-06-21", "time": "12:28",
              "diffuse_horizontal_lux": 15000, "direct_normal_lux": 70000},
      "sensors": [{"name": "p", "points": [[2, 0.3, 0.8, 0, 0, 1], [2, 1.5, 0.8, 0, 0, 1],
                                           [2, 3.5, 0.8, 0, 0, 1], [0.01, 2, 1.5, 1, 0, 0]]}]})";
    const std::string scenes[] = {kPartition, glazed_window(), kDiffusingPartition, sunlit};
    for (const std::string& text : scenes) {
        const Scene s = read_scene_text(text, "glazed.json");
        RunResult r;
        RunOptions opt;
        opt.settings = s.settings;
        opt.settings.max_patch_area_given = false;
        opt.settings.hierarchical = true;
        run_pipeline(s, opt, r);
        ASSERT_TRUE(r.hierarchical);
        std::printf(
            "%s: %zu leaves; emitted %.5g W, absorbed %.5g W, escaped by rays %.5g W, "
            "crossed clear glass %.4g W, sent on by diffusing glass %.4g W: balance %.2g\n",
            s.name.c_str(), r.hierarchy.leaves, r.energy.emitted, r.energy.absorbed,
            r.energy.escaped_rays, r.energy.transmitted, r.energy.diffused, r.energy.rel_error);
        // The hierarchy's balance holds to 2% (docs/accuracy.md): its links
        // are estimated one by one, and what reaches a pane and what
        // crosses it (the coverage rays) are estimated apart.
        EXPECT_LT(r.energy.rel_error, 0.02) << s.name;
        EXPECT_GT(r.energy.transmitted + r.energy.diffused, 0.0) << s.name;
        test::expect_path_traced(s, r, 200000, 11, 0.01);
    }
}
