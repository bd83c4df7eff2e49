// Radiosity solvers against exact answers: the closed furnace box
// B = E/(1 - rho), the integrating sphere, energy balance and agreement.
#include <gtest/gtest.h>

#include <cmath>

#include "core/photometry.h"
#include "core/progress.h"
#include "core/scene_reader.h"
#include "solvers/radiosity/radiosity_solver.h"
#include "test_util.h"

using namespace radsim;

namespace {

struct Solved {
    PatchMesh mesh;
    MeshingStats stats;
    std::unique_ptr<SceneGeometry> geo;
    FormFactors ff;
};

Solved prepare(const Scene& s, double patch_area, int rays = 0) {
    Solved r;
    MeshingOptions mo;
    mo.max_patch_area = patch_area;
    r.mesh = mesh_scene(s, mo, &r.stats);
    r.geo = std::make_unique<SceneGeometry>(r.mesh);
    FormFactorOptions fo;
    fo.rays_per_patch = rays;
    r.ff = compute_form_factors(*r.geo, fo);
    return r;
}

// A closed 2 x 1.5 x 1 m room of `wall` lit by a small ceiling lamp: the
// scene of the "changes nothing" tests below, which add to it.
void add_lamp_lit_room(Scene& s, int wall) {
    const int lamp = test::grey(s, "lamp", 0, 10);
    s.add_box({0, 0, 0}, {2, 1.5, 1}, wall, true, "room");
    s.add_polygon(test::rect_z(0.8, 0.6, 1.2, 0.9, 0.999, false, lamp));
}

// Solved to 1e-7 (asserting convergence), with its energy balance.
RadiositySolution solve_tight(const Solved& r, EnergyBalance& eb) {
    SolveOptions so;
    so.tolerance = 1e-7;
    RadiositySolution sol = solve_radiosity(r.mesh, r.ff, so);
    EXPECT_TRUE(sol.converged);
    eb = energy_balance(r.mesh, r.ff, sol.radiosity, sol.irradiance);
    return sol;
}

}  // namespace

class Furnace : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

// A closed box whose every surface emits E and reflects rho: B = E/(1 - rho) everywhere.
TEST_P(Furnace, ClosedBoxGivesEOverOneMinusRho) {
    auto [solver, rho] = GetParam();
    Scene s;
    int m = test::grey(s, "wall", rho, 1.0);
    s.add_box({0, 0, 0}, {2, 1.5, 1}, m, true, "box");
    Solved r = prepare(s, 0.1, 512);
    SolveOptions so;
    so.method = test::solver(solver);
    so.tolerance = 1e-7;
    so.max_iterations = 200000;
    RadiositySolution sol = solve_radiosity(r.mesh, r.ff, so);
    ASSERT_TRUE(sol.converged);
    double exact = 1.0 / (1 - rho);
    for (size_t i = 0; i < r.mesh.size(); ++i)
        ASSERT_NEAR(sol.radiosity[i].g, exact, 0.005 * exact) << "patch " << i;
    EnergyBalance eb = energy_balance(r.mesh, r.ff, sol.radiosity, sol.irradiance);
    EXPECT_LT(eb.rel_error, 1e-6);
    // Nothing escapes a closed box; what remains is the float storage of G (1e-7 per row).
    EXPECT_NEAR(eb.escaped, 0.0, 1e-6 * eb.emitted);
}

INSTANTIATE_TEST_SUITE_P(AllSolvers, Furnace,
                         ::testing::Combine(::testing::Values("jacobi", "gauss-seidel", "shooting",
                                                              "bicgstab"),
                                            ::testing::Values(0.5, 0.9, 0.99)));

// A closed room lit by one ceiling lamp, and the same room with a second,
// coincident copy of part of its floor (another material name, the same
// reflectance): physically the same room. Counted twice, the copy would
// receive the lamp's light in full on top of the floor (the lamp's row would
// sum to more than 1, "escaped" light turns negative) and reciprocity would
// fail between the two and everything they see.
TEST(Radiosity, CoincidentCopyOfAFloorChangesNothing) {
    auto solve = [](bool with_copy, double& floor_b, EnergyBalance& eb, double& covered) {
        Scene s;
        int wall = test::grey(s, "wall", 0.5), copy = test::grey(s, "copy", 0.5);
        add_lamp_lit_room(s, wall);
        if (with_copy) s.add_polygon(test::rect_z(0.5, 0.25, 1.5, 1.25, 0, true, copy));
        Solved r = prepare(s, 0.02, 1024);
        covered = r.stats.covered_area;
        RadiositySolution sol = solve_tight(r, eb);
        double sum = 0, area = 0;
        for (size_t i = 0; i < r.mesh.size(); ++i)
            if (r.mesh.normal[i].z > 0.5) {
                sum += sol.radiosity[i].g * r.mesh.area[i];
                area += r.mesh.area[i];
            }
        floor_b = sum / area;
    };
    double plain = 0, copied = 0, covered_plain = 0, covered = 0;
    EnergyBalance e_plain, e_copied;
    solve(false, plain, e_plain, covered_plain);
    solve(true, copied, e_copied, covered);
    EXPECT_EQ(covered_plain, 0.0);
    EXPECT_NEAR(covered, 1.0, 1e-9);
    EXPECT_NEAR(copied, plain, 0.005 * plain) << "mean floor radiosity";
    for (const EnergyBalance* e : {&e_plain, &e_copied}) {
        EXPECT_LT(e->rel_error, 1e-6);
        EXPECT_NEAR(e->escaped, 0.0, 1e-3 * e->emitted) << "a closed room";
    }
}

TEST(Radiosity, ABlockThroughTheFloorIsTheBlockOnTheFloor) {
    // A closed room with a 0.5 m block (sides and top) turned by 30°,
    // standing on the floor, and the same block reaching 0.3 m through the
    // floor (IFC products overlap like this: walls through slabs). Below the
    // one-sided floor nothing is lit, so the room is physically the same.
    // Floor patches that straddle the block's outline average the lit floor
    // with the part the block buries, and send part of their light into the
    // block, where it is lost: the room's reflected light comes out low.
    auto solve = [](double bottom, double& floor_power, double& ceiling_power, EnergyBalance& eb) {
        Scene s;
        int wall = test::grey(s, "wall", 0.6), block = test::grey(s, "block", 0.6);
        add_lamp_lit_room(s, wall);
        const auto foot = test::turned_square(1, 0.75, 0.5, 0.25, M_PI / 6);
        test::add_block_sides(s, foot, bottom, 0.5, block);
        InputPolygon top;
        top.vertices.assign(foot.begin(), foot.end());
        top.material = block;
        top.origin = "block top";
        s.add_polygon(top);
        Solved r = prepare(s, 0.1, 2048);
        RadiositySolution sol = solve_tight(r, eb);
        floor_power = ceiling_power = 0;
        for (size_t i = 0; i < r.mesh.size(); ++i) {
            if (r.mesh.material[i] != wall) continue;
            if (r.mesh.normal[i].z > 0.5) floor_power += sol.radiosity[i].g * r.mesh.area[i];
            if (r.mesh.normal[i].z < -0.5) ceiling_power += sol.radiosity[i].g * r.mesh.area[i];
        }
    };
    double floor_on = 0, ceiling_on = 0, floor_through = 0, ceiling_through = 0;
    EnergyBalance e_on, e_through;
    solve(0, floor_on, ceiling_on, e_on);
    solve(-0.3, floor_through, ceiling_through, e_through);
    // Measured (seed-to-seed and mesh-to-mesh): within 0.1%. Without the
    // outline of the crossing, floor -2.4% and ceiling -2.1%, and 0.8% of
    // the light escaped below the floor through block sides that straddle it.
    EXPECT_NEAR(floor_through, floor_on, 0.005 * floor_on) << "light the floor reflects";
    EXPECT_NEAR(ceiling_through, ceiling_on, 0.005 * ceiling_on) << "light the ceiling reflects";
    for (const EnergyBalance* e : {&e_on, &e_through}) {
        EXPECT_LT(e->rel_error, 1e-6);
        EXPECT_NEAR(e->escaped, 0.0, 1e-3 * e->emitted) << "nothing below the floor is lit";
    }
}

// Integrating sphere: F_ij = A_j / A, so with one patch emitting E and every
// patch reflecting rho the others reach rho E A_e / (A (1 - rho)).
TEST(IntegratingSphere, ConvergesToClosedForm) {
    // Flat facets see their neighbours a little differently from a true sphere,
    // so the facets next to the lamp keep a discretisation error; the mean,
    // the RMS and the worst facet away from the lamp converge as the sphere is refined.
    double prev_rms = HUGE_VAL, prev_mean = HUGE_VAL;
    for (int level : {1, 2, 3}) {
        Scene s;
        double rho = 0.8;
        int wall = test::grey(s, "wall", rho);
        int lamp = test::grey(s, "lamp", rho, 1.0);
        auto tris = test::icosphere_inward(1.0, level);
        for (size_t k = 0; k < tris.size(); ++k)
            s.add_polygon({tris[k], k == 0 ? lamp : wall, "sphere"});
        Solved r = prepare(s, 10.0);
        SolveOptions so;
        so.tolerance = 1e-8;
        RadiositySolution sol = solve_radiosity(r.mesh, r.ff, so);
        double A = r.mesh.total_area(), Ae = 0;
        Vec3 lamp_at;
        for (size_t i = 0; i < r.mesh.size(); ++i)
            if (!r.mesh.exitance[i].is_zero()) {
                Ae += r.mesh.area[i];
                lamp_at = r.mesh.centroid[i];
            }
        double exact = rho * 1.0 * Ae / (A * (1 - rho));
        double mean = 0, rms = 0, worst_far = 0;
        size_t n = 0;
        for (size_t i = 0; i < r.mesh.size(); ++i) {
            if (!r.mesh.exitance[i].is_zero()) continue;
            double e = (sol.radiosity[i].g - exact) / exact;
            mean += e;
            rms += e * e;
            ++n;
            if (length(r.mesh.centroid[i] - lamp_at) > 0.5)
                worst_far = std::max(worst_far, std::fabs(e));
        }
        mean = std::fabs(mean / n);
        rms = std::sqrt(rms / n);
        EXPECT_LT(mean, 0.005) << "level " << level;
        EXPECT_LT(mean, prev_mean) << "level " << level;
        EXPECT_LT(rms, prev_rms) << "level " << level;
        EXPECT_LT(worst_far, level == 3 ? 0.02 : 0.06) << "level " << level;
        prev_mean = mean;
        prev_rms = rms;
        EnergyBalance eb = energy_balance(r.mesh, r.ff, sol.radiosity, sol.irradiance);
        EXPECT_LT(eb.rel_error, 1e-6);
    }
}

class BundledScene : public ::testing::TestWithParam<std::string> {};

TEST_P(BundledScene, ReciprocityAndEnergyBalance) {
    Scene s = read_scene_file(test::source_path("data/" + GetParam() + "/scene.json"));
    Solved r = prepare(s, s.settings.max_patch_area);
    Eigen::SparseMatrix<float, Eigen::RowMajor, int> T = r.ff.G.transpose();
    EXPECT_LT((r.ff.G - T).norm(), 1e-6 * r.ff.G.norm()) << "A_i F_ij = A_j F_ji";
    // Rows sum to at most 1 within their error: the Monte Carlo rows are balanced
    // to what their rays measured; emitter rows carry the quadrature error of the
    // accurate kernel (well under its 1% requirement).
    for (size_t i = 0; i < r.mesh.size(); ++i) {
        ASSERT_GE(r.ff.row_sum[i], 0.0);
        double tol = r.mesh.exitance[i].is_zero() ? 1e-3 : 5e-3;
        ASSERT_LE(r.ff.row_sum[i] + r.ff.back[i], 1.0 + tol) << "row " << i;
    }
    SolveOptions so;
    so.tolerance = s.settings.tolerance;
    RadiositySolution sol = solve_radiosity(r.mesh, r.ff, so);
    ASSERT_TRUE(sol.converged);
    EnergyBalance eb = energy_balance(r.mesh, r.ff, sol.radiosity, sol.irradiance);
    EXPECT_LT(eb.rel_error, 1e-6) << "emitted " << eb.emitted << " absorbed " << eb.absorbed
                                  << " escaped " << eb.escaped;
    EXPECT_GT(eb.absorbed, 0);
}

INSTANTIATE_TEST_SUITE_P(Data, BundledScene,
                         ::testing::Values("cornell-box", "furnace", "office", "two-rooms",
                                           "luminous-ceiling"));

TEST(Solvers, AgreeOnTheCornellBox) {
    Scene s = read_scene_file(test::source_path("data/cornell-box/scene.json"));
    Solved r = prepare(s, s.settings.max_patch_area);
    std::vector<std::vector<Rgb>> results;
    const double tol = 1e-5;
    for (const char* m : {"jacobi", "gauss-seidel", "shooting", "bicgstab"}) {
        SolveOptions so;
        so.method = test::solver(m);
        so.tolerance = tol;
        RadiositySolution sol = solve_radiosity(r.mesh, r.ff, so);
        ASSERT_TRUE(sol.converged) << m;
        EXPECT_LE(sol.residual, tol) << m;
        results.push_back(sol.radiosity);
    }
    // Power-weighted difference against Jacobi, relative to the total: within the tolerance.
    for (size_t k = 1; k < results.size(); ++k) {
        double diff = 0, total = 0;
        for (size_t i = 0; i < r.mesh.size(); ++i) {
            diff += r.mesh.area[i] * std::fabs((results[k][i] - results[0][i]).sum());
            total += r.mesh.area[i] * results[0][i].sum();
        }
        EXPECT_LT(diff / total, 10 * tol) << "solver " << k;
    }
}

// The progress line shows a solve by its sweeps and its residual against
// the value it stops at (core/progress.h); the last one reported is the
// converged one.
TEST(Solvers, ReportSweepsAndResidualToTheProgressLine) {
    Scene s;
    int wall = test::grey(s, "wall", 0.5);
    add_lamp_lit_room(s, wall);
    Solved r = prepare(s, 0.1, 64);
    for (const char* solver : {"shooting", "jacobi", "gauss-seidel"}) {
        SolveOptions so;
        so.method = test::solver(solver);
        so.tolerance = 1e-5;
        progress_begin("before", 0);
        RadiositySolution sol = solve_radiosity(r.mesh, r.ff, so);
        ASSERT_TRUE(sol.converged) << solver;
        const ProgressState& p = progress();
        EXPECT_STREQ(p.stage.load(), "solve") << solver;
        EXPECT_GT(p.done.load(), 0u) << solver;
        if (so.method != SolverMethod::Shooting)  // shooting's iterations are shots
            EXPECT_GE(p.done.load(), size_t(sol.iterations)) << solver;
        EXPECT_GT(p.target.load(), 0.0) << solver;
        EXPECT_GT(p.residual.load(), 0.0) << solver;
        EXPECT_LE(p.residual.load(), p.target.load()) << solver;
    }
}

TEST(Solvers, NeverClaimConvergenceTheyDidNotReach) {
    Scene s;
    int m = test::grey(s, "wall", 0.99, 1.0);
    s.add_box({0, 0, 0}, {1, 1, 1}, m, true, "box");
    Solved r = prepare(s, 0.1, 256);
    for (const char* method : {"jacobi", "gauss-seidel", "shooting"}) {
        SolveOptions so;
        so.method = test::solver(method);
        so.tolerance = 1e-9;
        so.max_iterations = 3;
        RadiositySolution sol = solve_radiosity(r.mesh, r.ff, so);
        EXPECT_FALSE(sol.converged) << method;
        EXPECT_GT(sol.residual, 1e-9) << method;
        EXPECT_NEAR(sol.residual, relative_residual(r.mesh, r.ff, sol.radiosity), 1e-12) << method;
    }
}

// Rooms that exchange no light with the lit ones get no rows (skip_unlit), and
// the answer is the one computed with every row: a lit room (lamp facing down,
// so its ceiling is reached only in the second wave) beside a closed dark room.
TEST(UnlitRooms, AreLeftOutWithTheSameAnswer) {
    Scene s;
    int wall = test::grey(s, "wall", 0.6), lamp = test::grey(s, "lamp", 0.0, 100.0);
    s.add_box({0, 0, 0}, {2, 2, 2}, wall, true, "lit room");
    s.add_box({3, 0, 0}, {5, 2, 2}, wall, true, "dark room");
    s.add_polygon(test::rect_z(0.8, 0.8, 1.2, 1.2, 1.9, false, lamp));
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions on, off;
    off.skip_unlit = false;
    FormFactors a = compute_form_factors(geo, on), b = compute_form_factors(geo, off);
    size_t dark = 0;
    for (size_t i = 0; i < mesh.size(); ++i) dark += mesh.centroid[i].x > 2.5;
    EXPECT_EQ(a.unlit_rows, dark);
    EXPECT_EQ(b.unlit_rows, 0u);
    EXPECT_LT(a.rays, b.rays);
    SolveOptions so;
    so.tolerance = 1e-8;
    RadiositySolution sa = solve_radiosity(mesh, a, so), sb = solve_radiosity(mesh, b, so);
    double ceiling = 0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        if (mesh.centroid[i].x > 2.5) {
            EXPECT_EQ(luminance_y(sa.radiosity[i]), 0.0);
            EXPECT_EQ(luminance_y(sb.radiosity[i]), 0.0);
            continue;
        }
        if (mesh.centroid[i].z > 1.99) ceiling += luminance_y(sa.radiosity[i]);
        // The lit room's rows are the same rays either way.
        EXPECT_NEAR(luminance_y(sa.radiosity[i]), luminance_y(sb.radiosity[i]),
                    1e-5 * luminance_y(sb.radiosity[i]))
            << "patch " << i;
    }
    EXPECT_GT(ceiling, 0.0);
    EnergyBalance e = energy_balance(mesh, a, sa.radiosity, sa.irradiance);
    EXPECT_LT(e.rel_error, 1e-6);
}
