// Sensor irradiance against closed forms: points under, beside and at the
// corner of an emitter; occlusion; the closed furnace box.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "core/scene_reader.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/radiosity/form_factors.h"
#include "solvers/radiosity/radiosity_solver.h"
#include "solvers/sensors/sensors.h"
#include "solvers/sensors/stratified_gather.h"
#include "solvers/views/path_tracer.h"
#include "test_util.h"

using namespace radsim;

TEST(Sensors, DirectLightFromARectangularEmitter) {
    // A 2 x 1 m emitter at z = 1 facing down, exitance M = 100 W/m², nothing else.
    Scene s;
    int lamp = test::grey(s, "lamp", 0.0, 100.0);
    s.add_polygon(test::rect_z(0, 0, 2, 1, 1, false, lamp));
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    SensorSet set;
    set.name = "p";
    set.points = {{{0, 0, 0}, {0, 0, 1}},            // under a corner
                  {{1, 0.5, 0}, {0, 0, 1}},          // under the centre
                  {{3, 0.5, 0}, {0, 0, 1}},          // beside
                  {{1, 0.5, 1 - 1e-6}, {0, 0, 1}}};  // a micrometre below
    std::vector<double> exact = {100 * test::howell_point_corner_rectangle(2, 1, 1),
                                 100 * 4 * test::howell_point_corner_rectangle(1, 0.5, 1),
                                 100 * 2 *
                                     (test::howell_point_corner_rectangle(3, 0.5, 1) -
                                      test::howell_point_corner_rectangle(1, 0.5, 1)),
                                 100.0};
    auto r = compute_sensors(geo, {set}, {}, SensorOptions{});
    for (size_t k = 0; k < exact.size(); ++k)
        EXPECT_NEAR(r[0][k].total().g, exact[k], 1e-3 * exact[k]) << "point " << k;
}

TEST(Sensors, OccluderCastsAnExactShadow) {
    // An opaque square between the emitter and the sensor hides it completely.
    Scene s;
    int lamp = test::grey(s, "lamp", 0.0, 100.0);
    int black = test::grey(s, "black", 0.0);
    s.add_polygon(test::rect_z(-0.5, -0.5, 0.5, 0.5, 1, false, lamp));
    s.add_polygon(test::rect_z(-2, -2, 2, 2, 0.5, true, black));
    MeshingOptions mo;
    mo.max_patch_area = 0.5;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    // Patches see each other unhindered here, but the sensor below the sheet does not.
    EXPECT_TRUE(geo.convex());
    EXPECT_FALSE(geo.sees_all_unoccluded({0, 0, 0}));
    SensorSet set;
    set.name = "p";
    set.points = {{{0, 0, 0}, {0, 0, 1}}, {{0, 0, 0.75}, {0, 0, 1}}};
    auto r = compute_sensors(geo, {set}, {}, SensorOptions{});
    EXPECT_EQ(r[0][0].total().g, 0.0);
    EXPECT_NEAR(r[0][1].total().g, 100 * 4 * test::howell_point_corner_rectangle(0.5, 0.5, 0.25),
                1e-3 * 100 * 4 * test::howell_point_corner_rectangle(0.5, 0.5, 0.25));
}

TEST(Sensors, FurnaceBoxEverywhereAndInEveryDirection) {
    // Closed box, every surface emits M = 1 and reflects 0.5: irradiance 2 W/m² at any point, any
    // normal.
    Scene s;
    int m = test::grey(s, "wall", 0.5, 1.0);
    s.add_box({0, 0, 0}, {1, 1, 1}, m, true, "box");
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    std::vector<Rgb> B(mesh.size(), Rgb(2.0));
    SensorSet set;
    set.name = "p";
    set.points = {{{0.5, 0.5, 0.5}, {0, 0, 1}},
                  {{0.1, 0.2, 0.3}, normalize(Vec3(1, -2, 0.5))},
                  {{0.5, 0.5, 1e-6}, {0, 0, 1}},
                  {{0.999, 0.5, 0.5}, {-1, 0, 0}}};
    auto r = compute_sensors(geo, {set}, B, SensorOptions{});
    for (size_t k = 0; k < set.points.size(); ++k)
        EXPECT_NEAR(r[0][k].total().g, 2.0, 0.005 * 2) << "point " << k;
}

// A micrometre from a reflecting emitter, in a room that is not convex (so the
// reflected light is gathered with rays): the point sees almost only the patch
// above it, so its irradiance is that patch's radiosity M + ρ H — the gather
// rays must start short of the emitter, not beyond it. The same for a point on
// the floor, whose rays must not stop on the floor they leave. And the
// independent path tracer agrees at both.
TEST(Sensors, AMicrometreFromAReflectingEmitterAndOnTheFloor) {
    Scene s;
    int wall = test::grey(s, "wall", 0.5), lamp = test::grey(s, "ceiling", 0.7, 20.0);
    s.add_box({0, 0, 0}, {4, 3, 3}, wall, true, "room");
    s.add_polygon(
        test::rect_z(0, 0, 4, 3, 2.999, false, lamp));      // luminous ceiling just under the box's
    s.add_box({1, 1, 0}, {2, 2, 1}, wall, false, "block");  // makes the room non-convex
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    ASSERT_FALSE(geo.convex());
    FormFactors ff = compute_form_factors(geo, FormFactorOptions{});
    SolveOptions so;
    so.tolerance = 1e-8;
    RadiositySolution sol = solve_radiosity(mesh, ff, so);
    auto patch_under = [&](double x, double y, double z, double nz) {
        int best = -1;
        double d = HUGE_VAL;
        for (size_t i = 0; i < mesh.size(); ++i) {
            if (std::fabs(mesh.normal[i].z - nz) > 1e-9 || std::fabs(mesh.centroid[i].z - z) > 1e-9)
                continue;
            double e = std::hypot(mesh.centroid[i].x - x, mesh.centroid[i].y - y);
            if (e < d) d = e, best = int(i);
        }
        return best;
    };
    const Vec3 below_lamp{3.1, 2.3, 2.999 - 1e-6}, on_floor{3.1, 0.6, 0.0};
    int lamp_patch = patch_under(below_lamp.x, below_lamp.y, 2.999, -1),
        floor_patch = patch_under(on_floor.x, on_floor.y, 0, 1);
    ASSERT_GE(lamp_patch, 0);
    ASSERT_GE(floor_patch, 0);
    SensorSet set;
    set.name = "p";
    set.points = {{below_lamp, {0, 0, 1}}, {on_floor, {0, 0, 1}}};
    auto r = compute_sensors(geo, {set}, sol.radiosity, SensorOptions{});
    const double b_lamp = sol.radiosity[lamp_patch].g;
    EXPECT_GT(b_lamp, 20.5);  // the emitter reflects: B = M + ρ H
    EXPECT_NEAR(r[0][0].total().g, b_lamp, 2e-3 * b_lamp);
    // On the floor: the gather rays leave the floor and see the room.
    EXPECT_GT(r[0][1].total().g, 0.8 * sol.irradiance[floor_patch].g);
    EXPECT_LT(r[0][1].total().g, 1.2 * sol.irradiance[floor_patch].g);
    RenderOptions po;
    Rgb pt0 = path_traced_irradiance(geo, below_lamp, {0, 0, 1}, 20000, 5, po);
    Rgb pt1 = path_traced_irradiance(geo, on_floor, {0, 0, 1}, 20000, 6, po);
    EXPECT_NEAR(pt0.g, r[0][0].total().g, 0.01 * b_lamp);
    EXPECT_NEAR(pt1.g, r[0][1].total().g, 0.03 * r[0][1].total().g);
}

namespace {

// The bundled Cornell box, meshed at its own patch size.
struct CornellBox {
    Scene scene = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    PatchMesh mesh;
    std::unique_ptr<SceneGeometry> geo;
    CornellBox() {
        MeshingOptions mo;
        mo.max_patch_area = scene.settings.max_patch_area;
        mesh = mesh_scene(scene, mo);
        geo = std::make_unique<SceneGeometry>(mesh);
    }
};

}  // namespace

TEST(Sensors, APointAtTheFootOfABlockAgreesWithPathTracing) {
    // On the Cornell box's floor, 0.1 mm from the short block's face: half the
    // point's sky is that face, seen from so close that its patches' mean
    // radiosity is the wrong value for what the point sees (the face's foot is
    // darker). The near-field gather takes the light at the hit points instead.
    CornellBox box;
    const SceneGeometry& geo = *box.geo;
    const PatchMesh& mesh = box.mesh;
    FormFactorOptions fo;
    fo.rays_per_patch = 512;
    SolveOptions so;
    so.method = SolverMethod::GaussSeidel;
    so.tolerance = 1e-6;
    RadiositySolution sol = solve_radiosity(mesh, compute_form_factors(geo, fo), so);
    SensorSet set;
    set.name = "foot";
    set.points = {{{0.19236, 0.001, 0.08388}, {0, 1, 0}}};
    const double ref = luminance_y(
        path_traced_irradiance(geo, set.points[0].position, set.points[0].normal, 800000, 3, {}));
    SensorOptions on, off;
    off.near_field = 0;
    const double e_on = luminance_y(compute_sensors(geo, {set}, sol.radiosity, on)[0][0].total());
    const double e_off = luminance_y(compute_sensors(geo, {set}, sol.radiosity, off)[0][0].total());
    // Measured (bench sensors, 2.56M samples): +1.7% with two levels of near field, +3.6% with one;
    // +10% without (the reference here has 0.5% noise at 800k samples).
    EXPECT_NEAR(e_on, ref, 0.02 * ref);
    EXPECT_GT(std::fabs(e_off - ref), 0.06 * ref)
        << "the test no longer tells the near field from the patch mean";
}

TEST(Sensors, APointThatSeesALittleOfTheLampGetsItsShare) {
    // On the Cornell box's floor near the open front: the short block hides
    // all of the lamp but a sliver, which is 2% of the point's light. Group
    // tests of 64 and even 256 rays over the whole lamp came back all blocked
    // for most seeds (radsim's direct part was 0 there); a lamp found hidden
    // is now checked patch by patch. The direct part, for several seeds,
    // against path tracing to depth 1.
    CornellBox box;
    const SceneGeometry& geo = *box.geo;
    SensorSet set;
    set.name = "front";
    set.points = {{{0.08244, 0.001, 0.02796}, {0, 1, 0}}};
    RenderOptions direct_only;
    direct_only.max_depth = 1;
    const double ref = luminance_y(path_traced_irradiance(
        geo, set.points[0].position, set.points[0].normal, 400000, 9, direct_only));
    ASSERT_GT(ref, 0.0);
    double mean = 0;
    const int seeds = 6;
    for (int seed = 1; seed <= seeds; ++seed) {
        SensorOptions so;
        so.seed = uint64_t(seed);
        const double got = luminance_y(compute_sensors(geo, {set}, {}, so)[0][0].direct);
        EXPECT_NEAR(got, ref, 0.15 * ref) << "seed " << seed;
        mean += got / seeds;
    }
    EXPECT_NEAR(mean, ref, 0.05 * ref);
}

TEST(Sensors, APenumbraIsReadToItsStatedError) {
    // A 1 m lamp at z = 1 behind an oblique blocker edge at z = 0.5, whose
    // shadow line x = 0.2 + 0.2 y (seen from the point) crosses both of the
    // lamp's triangles: the direct light at (0.5, 0.5, 0) is M F of the lit
    // quadrilateral, in closed form. For 24 seeds the reading must lie
    // within 4.5 of its own standard errors of it (sensors.csv's bound
    // takes two), that standard error must meet the gather's 0.3% target,
    // and the mean error must be under half that of 128 rays a patch
    // (gather_rel_error 0, as before the target), which read 2-5% apart by
    // the seed by the Cornell box's blocks.
    Scene s;
    test::oblique_edge_scene(s);
    MeshingOptions mo;
    mo.max_patch_area = 1.0;
    const PatchMesh mesh = mesh_scene(s, mo);
    const SceneGeometry geo(mesh);
    SensorSet set;
    set.name = "p";
    set.points = {{{0.5, 0.5, 0}, {0, 0, 1}}};
    const std::array<Vec3, 4> lit = test::oblique_edge_lit();
    const double exact = 10 * point_to_polygon_factor({0.5, 0.5, 0}, {0, 0, 1}, lit.data(), 4);
    const int seeds = 24;
    double err_new = 0, err_old = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
        SensorOptions so;
        so.seed = uint64_t(seed);
        const SensorReading r = compute_sensors(geo, {set}, {}, so)[0][0];
        const double got = luminance_y(r.direct);
        EXPECT_GT(r.direct_std_error, 0) << "seed " << seed;
        EXPECT_LE(r.direct_std_error, so.gather_rel_error * got) << "seed " << seed;
        EXPECT_LE(std::fabs(got - exact), 4.5 * r.direct_std_error) << "seed " << seed;
        err_new += std::fabs(got - exact) / exact / seeds;
        so.gather_rel_error = 0;  // 128 rays a patch, no error of its own
        const SensorReading old = compute_sensors(geo, {set}, {}, so)[0][0];
        EXPECT_EQ(old.direct_std_error, 0);
        err_old += std::fabs(luminance_y(old.direct) - exact) / exact / seeds;
    }
    std::printf("[ penumbra ] mean error %.3f%% (128 rays a patch: %.3f%%)\n", 100 * err_new,
                100 * err_old);
    EXPECT_LT(err_new, 0.003);
    EXPECT_LT(err_new, err_old / 2);
}

TEST(Sensors, AGatherThroughADoorGetsTheRaysItNeeds) {
    // The bundled two rooms: room B is lit through its door, so most of its
    // points' reading is the gather, and the bright part of their sky is
    // small. At a fixed 2048 rays their gathered light spreads by up to 1.6%
    // of the reading from seed to seed; the gather goes on in further rounds
    // while its standard error is above 0.3%. Same radiosity,
    // six seeds, 16 of room B's points: the spread, and the mean against path
    // tracing.
    Scene scene = read_scene_file(test::source_path("data/two-rooms/scene.json"));
    MeshingOptions mo;
    mo.max_patch_area = scene.settings.max_patch_area;
    PatchMesh mesh = mesh_scene(scene, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions fo;
    fo.rays_per_patch = 1024;
    SolveOptions so;
    so.tolerance = 1e-6;
    RadiositySolution sol = solve_radiosity(mesh, compute_form_factors(geo, fo), so);
    const SensorSet* room_b = nullptr;
    for (const SensorSet& s : scene.sensor_sets)
        if (s.name == "room-b") room_b = &s;
    ASSERT_NE(room_b, nullptr);
    SensorSet set = *room_b;
    set.points.resize(std::min<size_t>(set.points.size(), 16));
    // Worst over the points of the gathered part's seed-to-seed standard
    // deviation, relative to the point's reading; `mean` gets the readings' means.
    auto spread_of = [&](const SensorOptions& base, std::vector<double>& mean) {
        const int seeds = 6;
        const size_t n = set.points.size();
        std::vector<double> g1(n, 0), g2(n, 0), t1(n, 0);
        for (int seed = 1; seed <= seeds; ++seed) {
            SensorOptions o = base;
            o.seed = uint64_t(seed);
            const auto r = compute_sensors(geo, {set}, sol.radiosity, o);
            for (size_t k = 0; k < n; ++k) {
                const double g = luminance_y(r[0][k].indirect);
                g1[k] += g / seeds;
                g2[k] += g * g / seeds;
                t1[k] += luminance_y(r[0][k].total()) / seeds;
            }
        }
        double worst = 0;
        for (size_t k = 0; k < n; ++k)
            worst = std::max(
                worst,
                std::sqrt(std::max(0.0, g2[k] - g1[k] * g1[k]) * seeds / (seeds - 1)) / t1[k]);
        mean = t1;
        return worst;
    };
    SensorOptions adaptive, fixed;
    fixed.max_gather_rays = fixed.gather_rays;
    std::vector<double> mean, mean_fixed;
    const double spread = spread_of(adaptive, mean), spread_fixed = spread_of(fixed, mean_fixed);
    // Measured: 0.58% (1.67% at a fixed 2048 rays).
    EXPECT_LT(spread, 0.008) << "worst seed-to-seed spread of room B's gathered light";
    EXPECT_GT(spread_fixed, 0.01)
        << "the test no longer tells the adaptive gather from a fixed one";
    for (size_t k = 0; k < set.points.size(); k += 5) {
        const double ref = luminance_y(path_traced_irradiance(
            geo, set.points[k].position, set.points[k].normal, 200000, 40 + k, {}));
        EXPECT_NEAR(mean[k], ref, 0.03 * ref)
            << "point " << k;  // the reference: about 1% noise at 200k samples
    }
}

TEST(Sensors, TheGatherHoldsItsErrorWhereAPointSeesLittle) {
    // Floor points under a black table in a black room see the one lit wall
    // (reflectance 0.8) only through the slit between the table's edge and
    // the floor: a thin strip near their horizon is all their light. Same
    // radiosity, 16 seeds of the gather at default settings. The gather's own
    // standard error must be the seed-to-seed spread it claims, and where it
    // says it met its target (gather_rel_error of the reading) it must have.
    // The previous rule (the spread of four RQMC rounds) claimed its target at
    // these points and spread up to 3%, 10 times it.
    Scene scene = read_scene_file(test::source_path("tests/data/obstruction/scene.json"));
    PatchMesh mesh = mesh_scene(scene, MeshingOptions{});
    SceneGeometry geo(mesh);
    SolveOptions so;
    so.tolerance = 1e-6;
    RadiositySolution sol = solve_radiosity(mesh, compute_form_factors(geo, {}), so);
    const SensorSet& set = scene.sensor_sets.at(0);
    const int seeds = 16;
    const size_t n = set.points.size();
    std::vector<double> s1(n, 0), s2(n, 0), claimed(n, 0);  // claimed: mean square std error
    SensorOptions opt;
    for (int seed = 1; seed <= seeds; ++seed) {
        opt.seed = uint64_t(seed);
        const auto r = compute_sensors(geo, {set}, sol.radiosity, opt);
        for (size_t k = 0; k < n; ++k) {
            const double y = luminance_y(r[0][k].total());
            s1[k] += y / seeds;
            s2[k] += y * y / seeds;
            claimed[k] += r[0][k].variance() / seeds;
        }
    }
    double ratio_sum = 0;
    int met = 0;
    for (size_t k = 0; k < n; ++k) {
        const double var = std::max(0.0, s2[k] - s1[k] * s1[k]) * seeds / (seeds - 1);
        ASSERT_GT(claimed[k], 0) << "point " << k;
        ratio_sum += var / claimed[k];
        if (std::sqrt(claimed[k]) <= opt.gather_rel_error * s1[k]) {
            ++met;
            // 16 seeds: the spread's own error is about 18% (1.5 at three sigma).
            EXPECT_LT(std::sqrt(var), 1.5 * opt.gather_rel_error * s1[k])
                << "point " << k << " met its target by its own estimate";
        }
    }
    // The spread over the claimed error, in variance, pooled over the points
    // (24 x 15 degrees of freedom: about 0.07 at one sigma). Measured: 1.11.
    EXPECT_NEAR(ratio_sum / n, 1.0, 0.3) << "the gather's standard error is not its spread";
    // The points close under the table cannot meet 0.3% at 32768 rays (up to
    // 2.5%): the report says so (sensor_summary, warn_gather).
    EXPECT_LT(met, int(n)) << "the scene no longer has points that see little";
    EXPECT_GT(met, 0);
}

TEST(StratifiedGather, UnbiasedWithAnHonestErrorOnAThinStrip) {
    // A bright strip 0.012 wide along one side of the unit square (the slit
    // under a table, as the concentric map puts it): exact mean 0.72. The
    // rounds after the first give their rays to the strata on the strip's
    // edge. Over 400 seeds the estimate's mean must be the exact one (a
    // stratum's samples pooled across rounds came out 12% low), and its
    // claimed standard error the spread. Measured: mean 0.7209, spread 4.6%
    // (plain Monte Carlo: 9.2%), spread / claimed in variance 0.96.
    auto f = [](double u1, double u2) {
        return u1 > 0.988 && std::abs(u2 - 0.5) < 0.3 ? 100.0 : 0.0;
    };
    const int seeds = 400;
    double m1 = 0, m2 = 0, claimed = 0;
    for (int seed = 0; seed < seeds; ++seed) {
        Rng rng(uint64_t(seed) + 1, 7);
        StratifiedGather g(2048);
        std::vector<StratifiedGather::Sample> samples;
        g.first_round(rng, samples);
        for (int round = 0; round < 8; ++round) {
            for (const auto& s : samples) {
                const double v = f(s.u1, s.u2);
                g.add(s.stratum, Rgb(v), v);
            }
            g.end_round();
            samples.clear();
            g.next_round(2048, rng, samples);
        }
        EXPECT_EQ(g.rays(), 8 * 2048);
        const double e = g.estimate_y();
        m1 += e / seeds;
        m2 += e * e / seeds;
        claimed += g.std_error_y() * g.std_error_y() / seeds;
    }
    const double var = (m2 - m1 * m1) * seeds / (seeds - 1);
    EXPECT_NEAR(m1, 0.72, 4 * std::sqrt(var / seeds)) << "biased";
    EXPECT_NEAR(var / claimed, 1.0, 0.25)
        << "claimed standard error " << std::sqrt(claimed) << ", spread " << std::sqrt(var);
}

TEST(StratifiedGather, TheAdaptiveGatherDoesNotStopOnAnEdgeItHasNotSeen) {
    // A point that sees the sky low through a window: a strip 12 times as
    // bright as the rest along the rim of the unit square, whose edges cut
    // strata (2 samples each in the first round). Where both of an edge
    // stratum's samples fall on one side, its own spread says 0; the first
    // round then claimed 0.3% and the gather stopped (the sunlit window
    // room's back point: 3 of 12 seeds, up to 2.6% off). The gather runs as
    // sensors do (a target of 0.3%, up to 16 rounds) over 300 seeds: its
    // mean must be the exact one, no reading may lie more than 4 claimed
    // standard errors off, and the claimed error must be the spread.
    // Measured: mean 1.10272 (exact 1.10264), spread 0.095%, claimed 0.100%;
    // trusting two samples, 5 seeds stopped after the first round, 8
    // readings lay beyond 4 claimed errors, spread 0.37% against 0.30%.
    const double lo = 0.9431, hi = 0.9957, a = 0.4113, b = 0.5887;
    auto f = [&](double u1, double u2) {
        return u1 > lo && u1 < hi && u2 > a && u2 < b ? 12.0 : 1.0;
    };
    const double exact = 1 + 11 * (hi - lo) * (b - a);
    const int seeds = 300;
    double m1 = 0, m2 = 0, claimed = 0;
    int far = 0, stopped_early = 0;
    for (int seed = 0; seed < seeds; ++seed) {
        Rng rng(uint64_t(seed) + 1, 11);
        StratifiedGather g(2048);
        std::vector<StratifiedGather::Sample> samples;
        const int pilot = g.run(rng, {32768, 0.003, 0.0}, samples,
                                [&](const std::vector<StratifiedGather::Sample>& round, bool) {
                                    for (const auto& s : round) {
                                        const double v = f(s.u1, s.u2);
                                        g.add(s.stratum, Rgb(v), v);
                                    }
                                });
        stopped_early += pilot == 2048;
        const double e = g.estimate_y(), se = g.std_error_y();
        far += std::fabs(e - exact) > 4 * se;
        m1 += e / seeds;
        m2 += e * e / seeds;
        claimed += se * se / seeds;
    }
    const double var = (m2 - m1 * m1) * seeds / (seeds - 1);
    EXPECT_NEAR(m1, exact, 4 * std::sqrt(var / seeds)) << "biased";
    EXPECT_EQ(stopped_early, 0);
    EXPECT_EQ(far, 0);
    EXPECT_NEAR(var / claimed, 1.0, 0.3)
        << "claimed standard error " << std::sqrt(claimed) << ", spread " << std::sqrt(var);
}

// A sensor inside a block (a solid: outward faces) or outside a closed room
// meets the backs of surfaces with most of its rays: it reads "inside", and
// one on the floor beside the block does not.
TEST(Sensors, PointsInsideASolidOrOutsideTheRoomAreMarked) {
    Scene scene = read_scene_text(R"({"radsim": 1,
      "materials": {"grey": {"reflectance": 0.5}, "lamp": {"emission": {"exitance": 100}}},
      "surfaces": [
        {"box": {"min": [0, 0, 0], "max": [4, 4, 3]}, "material": "grey", "faces": "inward"},
        {"box": {"min": [1, 1, 0], "max": [2, 2, 0.8]}, "material": "grey"},
        {"polygon": [[1.5, 1.5, 2.99], [2.5, 1.5, 2.99], [2.5, 2.5, 2.99], [1.5, 2.5, 2.99]], "material": "lamp"}],
      "sensors": [{"name": "s", "points": [[1.5, 1.5, 0.4, 0, 0, 1], [3, 3, 0.1, 0, 0, 1],
                                            [6, 2, 1, -1, 0, 0], [1.5, 1.5, 0.4, 1, 0, 0]]}]})",
                                  "inside.json");
    PatchMesh mesh = mesh_scene(scene, MeshingOptions{});
    SceneGeometry geo(mesh);
    SolveOptions so;
    const RadiositySolution sol = solve_radiosity(mesh, compute_form_factors(geo, {}), so);
    const auto r = compute_sensors(geo, scene.sensor_sets, sol.radiosity, SensorOptions{});
    EXPECT_TRUE(r[0][0].inside);   // in the block, facing up
    EXPECT_FALSE(r[0][1].inside);  // on the floor
    EXPECT_TRUE(r[0][2].inside);   // outside the room, facing its wall
    EXPECT_TRUE(r[0][3].inside);   // in the block, facing its side
}
