// The sensors' error estimate (pipeline/error_estimate.h) against the truth:
// its arithmetic on made-up readings, a lamp over a floor whose sensors'
// exact irradiance is a quadrature of the closed-form point-to-polygon
// factor, and the bundled Cornell box's probes against path tracing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/photometry.h"
#include "core/scene_reader.h"
#include "pipeline/bundled_data.h"
#include "pipeline/pipeline.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/views/path_tracer.h"

namespace radsim {
namespace {

SensorReading reading(double y, double sigma, bool inside = false) {
    SensorReading r;
    r.direct = Rgb(y);  // grey: luminance_y(Rgb(y)) = y
    r.std_error = sigma;
    r.inside = inside;
    return r;
}

TEST(ErrorEstimate, IsTheCoarserPatchesDifferenceLessTheGathersNoise) {
    // Set 0: every point 1% above its coarse twin, no gather noise: b is
    // that relative difference, and each bound b Y.
    // Set 1: the difference is the gathers' noise alone, d^2 = sigma_h^2 +
    // sigma_2h^2 at every point: b = 0, the bound 2 sigma_h.
    // Set 2: a point inside (no bound), a dark point (out of the pool, its
    // own difference its bound) and two points that differ by 2% and 0%:
    // the pool's mean of (d / Y)^2 is 2e-4 = b^2, the first point's bound its
    // own 2%, the second's b.
    std::vector<std::vector<SensorReading>> fine(3), coarse(3);
    for (double y : {1.0, 2.0, 5.0}) {
        fine[0].push_back(reading(y, 0));
        coarse[0].push_back(reading(y / 1.01, 0));
        fine[1].push_back(reading(y, 0.003 * y));
        coarse[1].push_back(reading(y + 0.005 * y, 0.004 * y));
    }
    fine[2] = {reading(1, 0, true), reading(1e-4, 0), reading(1, 0), reading(1, 0)};
    coarse[2] = {reading(3, 0), reading(2e-4, 0), reading(0.98, 0), reading(1, 0)};
    const SensorErrorEstimate e = combine_sensor_error(fine, coarse);
    ASSERT_TRUE(e.estimated);
    const double d = 1 - 1 / 1.01;  // relative difference of set 0
    EXPECT_EQ(e.sets[0].points, 3u);
    EXPECT_NEAR(e.sets[0].solution_rel, d, 1e-9);
    EXPECT_NEAR(e.bound[0][2], d * 5.0, 1e-9);
    EXPECT_NEAR(e.sets[0].bound_rel_median, d, 1e-9);
    EXPECT_NEAR(e.sets[1].solution_rel, 0, 1e-9);
    EXPECT_NEAR(e.bound[1][1], 2 * 0.003 * 2.0, 1e-9);
    EXPECT_NEAR(e.sets[1].gather_rel_rms, 0.003, 1e-12);
    EXPECT_TRUE(std::isnan(e.bound[2][0]));
    EXPECT_EQ(e.sets[2].points, 2u);
    const double b = std::sqrt(2e-4);
    EXPECT_NEAR(e.sets[2].solution_rel, b, 1e-12);
    EXPECT_NEAR(e.bound[2][1], 1e-4, 1e-12);  // its own difference, above b Y
    EXPECT_NEAR(e.bound[2][2], 0.02, 1e-12);
    EXPECT_NEAR(e.bound[2][3], b, 1e-12);
    EXPECT_NEAR(e.sets[2].bound_rel_max, 0.02, 1e-12);
}

// A 1 m square lamp (exitance 1, black) 1 m over a 4 m square grey floor
// (rho 0.5), nothing else: the floor's radiosity is rho times the lamp's
// closed-form factor, B(x) = rho F(x -> lamp), and a sensor at height h
// facing down reads E(p) = int B(x) h^2 / (pi r^4) dA, the floor's light
// alone (the lamp is behind it). Midpoint quadrature on a 1200^2 grid: the
// integrand is smooth, and halving the grid changes it below 1e-6.
const char* kLampOverFloor = R"({"radsim": 1, "name": "lamp-over-floor",
  "materials": {"lamp": {"reflectance": 0, "emission": {"exitance": 1}},
                "floor": {"reflectance": 0.5}},
  "surfaces": [
    {"polygon": [[-0.5,-0.5,1], [-0.5,0.5,1], [0.5,0.5,1], [0.5,-0.5,1]], "material": "lamp"},
    {"polygon": [[-2,-2,0], [2,-2,0], [2,2,0], [-2,2,0]], "material": "floor"}],
  "sensors": [{"name": "down", "points": [
    [0,0,0.5, 0,0,-1], [0.6,0.3,0.5, 0,0,-1], [1.2,0,0.5, 0,0,-1], [1.5,1.5,0.5, 0,0,-1],
    [0.45,0.45,0.2, 0,0,-1], [0.55,0,0.1, 0,0,-1]]}]})";

double exact_down(const Vec3& p) {
    const Vec3 lamp[4] = {{-0.5, -0.5, 1}, {-0.5, 0.5, 1}, {0.5, 0.5, 1}, {0.5, -0.5, 1}};
    const int n = 1200;
    const double step = 4.0 / n;
    double sum = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const Vec3 x{-2 + (i + 0.5) * step, -2 + (j + 0.5) * step, 0};
            const double b = 0.5 * point_to_polygon_factor(x, {0, 0, 1}, lamp, 4);
            const Vec3 r = p - x;
            const double r2 = dot(r, r);
            sum += b * p.z * p.z / (kPi * r2 * r2);
        }
    return sum * step * step;
}

// Solves the scene at patch area `a` with the estimate (and without refining
// to the tolerance: `refine`); returns it, the readings in `y`.
SensorErrorEstimate solve_with_estimate(const Scene& s, double a, std::vector<double>& y,
                                        bool refine = false) {
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.max_patch_area = a;
    opt.settings.max_patch_area_given = true;
    opt.estimate_error = true;
    opt.refine_to_target = refine;
    RunResult r;
    run_pipeline(s, opt, r);
    y.clear();
    for (const SensorReading& x : r.sensors[0]) y.push_back(luminance_y(x.total()));
    return r.error_estimate;
}

TEST(ErrorEstimate, BoundsThePatchesErrorUnderALampOverAFloor) {
    const Scene s = read_scene_text(kLampOverFloor, "lamp-over-floor.json");
    const auto& pts = s.sensor_sets[0].points;
    std::vector<double> exact;
    for (const SensorPoint& p : pts) exact.push_back(exact_down(p.position));
    double median_bound[2] = {0, 0};
    const double areas[2] = {0.1, 0.00625};
    for (int level = 0; level < 2; ++level) {
        std::vector<double> y;
        const SensorErrorEstimate e = solve_with_estimate(s, areas[level], y);
        ASSERT_TRUE(e.estimated);
        double worst = 0;
        for (size_t k = 0; k < pts.size(); ++k) {
            const double err = std::fabs(y[k] - exact[k]), u = e.bound[0][k];
            std::printf("area %g, point %zu: exact %.6f, radsim %.6f (%+.3f%%), bound %.3f%%\n",
                        areas[level], k, exact[k], y[k], 100 * (y[k] - exact[k]) / exact[k],
                        100 * u / y[k]);
            EXPECT_LE(err, u) << "point " << k << " at patch area " << areas[level];
            worst = std::max(worst, err / exact[k]);
        }
        median_bound[level] = e.sets[0].bound_rel_median;
        // The bound is an estimate, not a blanket: within 4x the worst error.
        EXPECT_LT(median_bound[level], 4 * worst) << "patch area " << areas[level];
    }
    // Sixteen times smaller patches: the bound falls with the error.
    EXPECT_LT(median_bound[1], median_bound[0] / 3);
}

// The hierarchical mesh's estimate (its twin: twice the tolerance, leaves of
// 4x the resolution area) under the same lamp, at a coarse tolerance and at
// the default: every point within its bound, the bound within 4x the worst
// error, and smaller at the finer tolerance. Measured: at 1e-1 errors up to
// 1.6% under bounds of 4.0-6.4%; at 1e-2 up to 0.40% under 0.44-0.92%.
// (This test found two faults of the hierarchy in the open: cluster links
// whose centre lay almost in the floor's plane gave the floor far from the
// lamp none of its light, 29% dark, and the row normalisation's weights
// pulled the floor 0.3% dark: link_estimate.cpp, hierarchical_solver.cpp.)
TEST(ErrorEstimate, BoundsTheHierarchysErrorUnderALampOverAFloor) {
    const Scene s = read_scene_text(kLampOverFloor, "lamp-over-floor.json");
    const auto& pts = s.sensor_sets[0].points;
    std::vector<double> exact;
    for (const SensorPoint& p : pts) exact.push_back(exact_down(p.position));
    const double tolerances[2] = {1e-1, 1e-2};
    double median_bound[2] = {0, 0};
    for (int level = 0; level < 2; ++level) {
        RunOptions opt;
        opt.settings = s.settings;
        opt.settings.hierarchical = true;
        opt.settings.tolerance = tolerances[level];
        opt.estimate_error = true;
        opt.refine_to_target = false;
        RunResult r;
        run_pipeline(s, opt, r);
        const SensorErrorEstimate& e = r.error_estimate;
        ASSERT_TRUE(e.estimated);
        double worst = 0;
        for (size_t k = 0; k < pts.size(); ++k) {
            const double y = luminance_y(r.sensors[0][k].total());
            const double err = std::fabs(y - exact[k]), u = e.bound[0][k];
            std::printf(
                "tolerance %g (%zu leaves, twin %zu), point %zu: exact %.6f, radsim %.6f "
                "(%+.3f%%), bound %.3f%%\n",
                tolerances[level], r.mesh.size(), e.coarse_patches, k, exact[k], y,
                100 * (y - exact[k]) / exact[k], 100 * u / y);
            EXPECT_LE(err, u) << "point " << k << " at tolerance " << tolerances[level];
            worst = std::max(worst, err / exact[k]);
        }
        median_bound[level] = e.sets[0].bound_rel_median;
        EXPECT_LT(median_bound[level], 4 * worst) << "tolerance " << tolerances[level];
    }
    EXPECT_LT(median_bound[1], median_bound[0] / 2);
}

// A max_patch_area given caps the hierarchy's leaves: no leaf above it, and
// the resolution area (below which receivers are split no further) no
// larger. (It was left at 0, so that nothing but the oracle ended the splits:
// the Cornell box at its own 0.0005 m² had not finished after 200 s.)
TEST(ErrorEstimate, AGivenPatchAreaCapsTheHierarchysLeaves) {
    const Scene s = read_scene_text(kLampOverFloor, "lamp-over-floor.json");
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.hierarchical = true;
    opt.settings.max_patch_area = 0.05;
    opt.settings.max_patch_area_given = true;
    opt.estimate_error = false;
    RunResult r;
    run_pipeline(s, opt, r);
    const double res = r.hierarchy.resolution_area;
    EXPECT_GT(res, 0.0);
    EXPECT_LE(res, 0.05);
    double smallest = HUGE_VAL, largest = 0;
    for (size_t p = 0; p < r.mesh.size(); ++p) {
        smallest = std::min(smallest, r.mesh.area[p]);
        largest = std::max(largest, r.mesh.area[p]);
    }
    EXPECT_LE(largest, 0.05 * (1 + 1e-9));
    EXPECT_GE(smallest, 0.25 * res * (1 - 1e-9));  // split only while above it
}

// The tolerance decides the patches: from patches of 0.1 m² (errors up to
// 2.4%, median bound 5.8%), the solve refines until every set's median bound
// is within the default 1%, and then the true error is within it too.
TEST(ErrorEstimate, RefinesThePatchesUntilTheToleranceIsMet) {
    const Scene s = read_scene_text(kLampOverFloor, "lamp-over-floor.json");
    const auto& pts = s.sensor_sets[0].points;
    std::vector<double> y;
    const SensorErrorEstimate e = solve_with_estimate(s, 0.1, y, true);
    EXPECT_TRUE(e.met);
    EXPECT_EQ(e.stopped, "met");
    EXPECT_GE(e.levels, 1);
    EXPECT_DOUBLE_EQ(e.target_rel, 1e-2);
    EXPECT_LE(e.sets[0].bound_rel_median, 1e-2);
    EXPECT_DOUBLE_EQ(e.coarse_patch_area, 0.1 / std::pow(4.0, e.levels - 1));
    for (size_t k = 0; k < pts.size(); ++k) {
        const double exact = exact_down(pts[k].position);
        EXPECT_LE(std::fabs(y[k] - exact), e.bound[0][k]) << "point " << k;
        EXPECT_LT(std::fabs(y[k] - exact), 1e-2 * exact) << "point " << k;
    }
}

// The bundled Cornell box on patches 8x its own area (a coarse mesh, whose
// error is a few times the gather's): each probe's path-traced irradiance
// lies within the bound, with the reference's own 3 sigma allowed.
TEST(ErrorEstimate, HoldsTheCornellBoxProbesOnCoarsePatches) {
    const Scene s = read_scene_file(bundled_scene_path());
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.max_patch_area = 8 * s.settings.max_patch_area;
    opt.estimate_error = true;
    opt.refine_to_target = false;
    RunResult r;
    run_pipeline(s, opt, r);
    ASSERT_TRUE(r.error_estimate.estimated);
    size_t probes = 0;
    while (s.sensor_sets[probes].name != "probes") ++probes;
    const auto& pts = s.sensor_sets[probes].points;
    RenderOptions ro;
    size_t within = 0;
    for (size_t k = 0; k < pts.size(); ++k) {
        double var = 0;
        const int paths = 40000;
        const double ref = luminance_y(path_traced_irradiance(
            *r.geometry, pts[k].position, pts[k].normal, paths, 0xe57 + k, ro, nullptr, &var));
        const double sigma = std::sqrt(var / paths), y = luminance_y(r.sensors[probes][k].total());
        const double u = r.error_estimate.bound[probes][k];
        std::printf("probe %zu: radsim %.5g, path %.5g +- %.2f%% (%+.2f%%), bound %.2f%%\n", k, y,
                    ref, 100 * sigma / ref, 100 * (y - ref) / ref, 100 * u / y);
        within += std::fabs(y - ref) <= std::sqrt(u * u + 9 * sigma * sigma);
    }
    // About 95% bounds: all eight, or seven (a 1-in-20 miss is the bound's
    // own confidence).
    EXPECT_GE(within, pts.size() - 1);
}

}  // namespace
}  // namespace radsim

namespace radsim {

// The estimate is an addition to the answer, not a condition of it: where
// its solve on coarser patches does not fit in what the solve's matrix
// leaves of the memory limit (too little for its patches at all: a limit;
// or room for its patches but not for the matrix that --solver jacobi
// needs), the estimate is skipped with the reason and the answer stands.
TEST(ErrorEstimate, IsSkippedWhereItsSolveDoesNotFitWhatTheSolveLeaves) {
    const Scene s = read_scene_text(kLampOverFloor, "lamp-over-floor.json");
    RunOptions opt;
    opt.settings = s.settings;
    opt.settings.max_patch_area = 0.05;
    opt.settings.max_patch_area_given = true;
    opt.settings.solver = SolverMethod::Jacobi;
    RunResult r;
    run_pipeline(s, opt, r);
    const double held = double(r.ff.G.nonZeros()) * (sizeof(float) + sizeof(int));
    // The coarser solve's patches: 4 x 0.05 m² each.
    const double coarse_patches = s.total_area() / 0.2;
    for (const double left : {1.0, 1000 * coarse_patches}) {
        RunOptions o = opt;
        o.estimate_error = true;
        o.memory_limit = held + left;
        r.error_estimate = SensorErrorEstimate{};
        ASSERT_NO_THROW(estimate_sensor_error(s, o, r)) << "left " << left << " bytes";
        EXPECT_FALSE(r.error_estimate.estimated) << "left " << left << " bytes";
        EXPECT_FALSE(r.error_estimate.skipped.empty()) << "left " << left << " bytes";
        std::printf("left %.3g bytes: skipped: %s\n", left, r.error_estimate.skipped.c_str());
    }
    // Refining to the tolerance (from 0.1 m², where it goes on: the test
    // above) within a limit just over the first solve's matrix: the finer
    // solve does not fit, and the run ends with the answer it has.
    RunOptions coarse = opt;
    coarse.settings.max_patch_area = 0.1;
    RunResult first;
    run_pipeline(s, coarse, first);
    size_t emitting = 0;
    for (const Rgb& e : first.mesh.exitance) emitting += !e.is_zero();
    RunOptions o = coarse;
    o.estimate_error = o.refine_to_target = true;
    o.memory_limit = 1.05 * estimate_form_factor_bytes(first.mesh.size(), first.ff.rays_per_patch,
                                                       emitting, false);
    RunResult refined;
    ASSERT_NO_THROW(run_pipeline(s, o, refined));
    std::printf("refining within %.3g MB: stopped '%s', skipped '%s'\n", o.memory_limit / 1e6,
                refined.error_estimate.stopped.c_str(), refined.error_estimate.skipped.c_str());
    EXPECT_TRUE(refined.error_estimate.stopped == "memory" ||
                !refined.error_estimate.skipped.empty());
    EXPECT_EQ(refined.mesh.size(), first.mesh.size());
}

}  // namespace radsim
