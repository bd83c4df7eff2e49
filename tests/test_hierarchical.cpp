// Hierarchical radiosity with clustering (solvers/hierarchical/) against
// exact answers: a closed box's E/(1-rho), the power a closed furnace holds,
// Howell's closed-form factors, clustering against no clustering, and what
// the oracle refines.
#include <tbb/global_control.h>

#include "meshing/mesher.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/hierarchical/hierarchical_solver.h"
#include "solvers/hierarchical/mean_free_path.h"
#include "test_util.h"

namespace radsim {
namespace {

using test::grey;
using test::rect_z;

struct Solved {
    PatchMesh coarse;
    std::unique_ptr<SceneGeometry> geo;
    HierarchicalResult r;
};

// The coarse mesh of input elements at `patch_area`, solved hierarchically.
std::unique_ptr<Solved> solve(Scene& s, const HierarchicalOptions& opt, double patch_area = 1.0) {
    auto out = std::make_unique<Solved>();
    s.resolve_emission();
    MeshingOptions mo;
    mo.max_patch_area = patch_area;
    out->coarse = mesh_scene(s, mo);
    out->geo = std::make_unique<SceneGeometry>(out->coarse);
    out->r = solve_hierarchical(*out->geo, opt);
    return out;
}

double mean_radiosity(const Solved& s, int material) {
    double ab = 0, a = 0;
    const PatchMesh& m = s.r.leaves;
    for (size_t p = 0; p < m.size(); ++p)
        if (m.material[p] == material) {
            ab += m.area[p] * s.r.solution.radiosity[p].sum() / 3;
            a += m.area[p];
        }
    return ab / a;
}

// A 4 x 4 floor of reflectance 0.5 (material 0) under a 0.2 x 0.2 lamp of
// exitance 100 facing down at `height`, centred.
Scene lamp_over_floor(double height) {
    Scene s;
    const int w = grey(s, "w", 0.5);
    const int lamp = grey(s, "lamp", 0.0, 100.0);
    s.add_polygon(rect_z(0, 0, 4, 4, 0, true, w));
    s.add_polygon(rect_z(1.9, 1.9, 2.1, 2.1, height, false, lamp));
    return s;
}

// The mean radiosity of the leaves on the floor (z = 0, facing up) between x0 and x1.
double floor_mean(const Solved& s, double x0, double x1) {
    double ab = 0, area = 0;
    const PatchMesh& m = s.r.leaves;
    for (size_t p = 0; p < m.size(); ++p)
        if (m.normal[p].z > 0.9 && m.centroid[p].z < 0.01 && m.centroid[p].x > x0 &&
            m.centroid[p].x < x1) {
            ab += m.area[p] * s.r.solution.radiosity[p].sum() / 3;
            area += m.area[p];
        }
    return ab / area;
}

// A closed box of 2 x 3 x 1.5 whose every face emits E and reflects rho:
// B = E / (1 - rho) everywhere.
TEST(Hierarchical, ClosedUniformBoxGivesEOverOneMinusRho) {
    Scene s;
    const int w = grey(s, "w", 0.6, 1.0);
    s.add_box({0, 0, 0}, {2, 3, 1.5}, w, true, "box");
    HierarchicalOptions opt;
    opt.tolerance = 1e-3;
    opt.normalise_rows = false;  // the links as they are
    auto out = solve(s, opt, 0.5);
    const double want = 1.0 / (1 - 0.6);
    double worst = 0;
    for (const Rgb& b : out->r.solution.radiosity)
        worst = std::max(worst, std::fabs(b.sum() / 3 - want) / want);
    // The links' factors are estimates: each receiver's sum of factors is 1
    // to the oracle's tolerance, amplified by 1 / (1 - rho) = 2.5 at most.
    EXPECT_LT(worst, 2.5e-2);
    EXPECT_NEAR(mean_radiosity(*out, w), want, 1e-2 * want);
    EXPECT_TRUE(out->r.solution.converged);
    EXPECT_EQ(out->r.energy.escaped_rays, 0.0);  // nothing leaves a closed box
    EXPECT_LT(out->r.energy.rel_error, 1e-2);

    // Row normalisation (the default): a leaf whose rays all see the box
    // (T = 1) has its row scaled to 1 and, all sources being equal, gets
    // E / (1 - rho) to the solve's own tolerance. (At tolerance 1e-3 one leaf
    // in 224k, by a wall, had a grazing ray land on a back: 63/64, 1% low.)
    opt.normalise_rows = true;
    opt.tolerance = 1e-2;  // holds at any tolerance; coarser is quicker
    Scene again;
    again.add_box({0, 0, 0}, {2, 3, 1.5}, grey(again, "w", 0.6, 1.0), true, "box");
    auto scaled = solve(again, opt, 0.5);
    const PatchMesh& m = scaled->r.leaves;
    double exact = 0, area = 0, worst_scaled = 0;
    for (size_t p = 0; p < m.size(); ++p) {
        const double e = std::fabs(scaled->r.solution.radiosity[p].sum() / 3 - want) / want;
        exact += e < 1e-3 ? m.area[p] : 0;
        area += m.area[p];
        worst_scaled = std::max(worst_scaled, e);
    }
    EXPECT_GT(exact / area, 0.999);  // the unscaled run above: 0.26 (measured)
    EXPECT_LT(worst_scaled, 0.6 * worst);
    EXPECT_TRUE(scaled->r.solution.converged);
}

// A closed furnace lit by one lamp: all light arrives somewhere, so the
// power arriving is emitted / (1 - rho) and the power absorbed the emitted.
TEST(Hierarchical, ClosedFurnaceHoldsEmittedOverOneMinusRho) {
    Scene s;
    const int w = grey(s, "w", 0.7);
    const int lamp = grey(s, "lamp", 0.0, 50.0);
    s.add_box({0, 0, 0}, {4, 4, 3}, w, true, "room");
    s.add_polygon(rect_z(1.8, 1.8, 2.2, 2.2, 2.99, false, lamp));
    HierarchicalOptions opt;
    opt.tolerance = 3e-2;
    auto out = solve(s, opt, 1.0);
    const PatchMesh& m = out->r.leaves;
    double emitted = 0, arriving = 0;
    for (size_t p = 0; p < m.size(); ++p) {
        emitted += m.area[p] * m.exitance[p].sum() / 3;
        arriving += m.area[p] * out->r.solution.irradiance[p].sum() / 3;
    }
    EXPECT_NEAR(emitted, 0.16 * 50, 1e-9);
    EXPECT_NEAR(arriving, emitted / (1 - 0.7), 0.02 * emitted / 0.3);
    EXPECT_NEAR(out->r.energy.absorbed, emitted, 0.02 * emitted);
    EXPECT_GT(out->r.stats.leaves, out->r.stats.input_elements);  // the lamp's light refined it
}

// Howell C-11 and C-14: unit squares facing each other at distance 1
// (F = 0.19982) and at right angles sharing an edge (F = 0.20004). The
// receiver reflects rho, the emitter is black: B_r = rho F E.
TEST(Hierarchical, ParallelAndPerpendicularSquaresMatchHowell) {
    for (bool perpendicular : {false, true}) {
        Scene s;
        const int e = grey(s, "e", 0.0, 1.0);
        const int r = grey(s, "r", 0.5);
        s.add_polygon(rect_z(0, 0, 1, 1, 0, true, e));
        if (perpendicular) {
            InputPolygon wall;  // the plane x = 0, facing +x
            wall.vertices = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
            wall.material = r;
            wall.origin = "wall";
            s.add_polygon(wall);
        } else {
            s.add_polygon(rect_z(0, 0, 1, 1, 1, false, r));
        }
        HierarchicalOptions opt;
        opt.tolerance = 1e-3;
        auto out = solve(s, opt, 1.0);
        const double F = perpendicular ? 0.20004 : 0.19982;
        EXPECT_NEAR(mean_radiosity(*out, r), 0.5 * F, 0.005 * 0.5 * F) << perpendicular;
    }
}

// The energy balance's escape, by each leaf's own rays, against the exact
// one of Howell's facing squares (C-11, F = 0.19982): of the emitter's unit
// power 1 - F leaves at once, the receiver absorbs (1 - rho) F and reflects
// rho F, of which the black emitter takes F again and the rest leaves.
TEST(Hierarchical, EscapeOfFacingSquaresIsExact) {
    Scene s;
    const int e = grey(s, "e", 0.0, 1.0);
    const int r = grey(s, "r", 0.5);
    s.add_polygon(rect_z(0, 0, 1, 1, 0, true, e));
    s.add_polygon(rect_z(0, 0, 1, 1, 1, false, r));
    HierarchicalOptions opt;
    opt.tolerance = 1e-2;
    // The emitter stays two leaves: 4096 rays each put the escape's standard
    // error near 0.3%. (Points and directions from one digitally shifted
    // sequence had it 2% high.)
    opt.coverage_rays = 4096;
    auto out = solve(s, opt, 1.0);
    const double F = 0.19982, rho = 0.5;
    const double escaped = (1 - F) + rho * F * (1 - F), absorbed = (1 - rho) * F + rho * F * F;
    EXPECT_NEAR(out->r.energy.emitted, 1.0, 1e-9);
    EXPECT_NEAR(out->r.energy.escaped_rays, escaped, 1e-2 * escaped);
    EXPECT_NEAR(out->r.energy.absorbed, absorbed, 1e-2 * absorbed);
    EXPECT_LT(out->r.energy.rel_error, 1e-2);
    // The links' row sums against the rays': each leaf's ratio carries the
    // rays' noise (3% of T = 0.2 at 4096 rays; the two emitter leaves hold
    // half the area), so the 1st-99th percentiles are held to 10%: links
    // that lose or add a tenth of a leaf's light break it.
    EXPECT_GT(out->r.stats.row_scale_p01, 0.9);
    EXPECT_LT(out->r.stats.row_scale_p99, 1.1);
}

// Two rooms side by side, one lit, one lit only through a door: the answer
// with clusters is the answer without, within the tolerance.
Scene two_rooms() {
    Scene s;
    const int w = grey(s, "w", 0.6);
    const int lamp = grey(s, "lamp", 0.0, 40.0);
    s.add_polygon(rect_z(0, 0, 8, 4, 0, true, w));
    s.add_polygon(rect_z(0, 0, 8, 4, 3, false, w));
    auto wall = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
        InputPolygon p;
        p.vertices = {a, b, c, d};
        p.material = w;
        p.origin = "wall";
        s.add_polygon(p);
    };
    wall({0, 0, 0}, {8, 0, 0}, {8, 0, 3}, {0, 0, 3});  // y = 0, facing +y
    wall({8, 4, 0}, {0, 4, 0}, {0, 4, 3}, {8, 4, 3});  // y = 4, facing -y
    wall({0, 4, 0}, {0, 0, 0}, {0, 0, 3}, {0, 4, 3});  // x = 0, facing +x
    wall({8, 0, 0}, {8, 4, 0}, {8, 4, 3}, {8, 0, 3});  // x = 8, facing -x
    // The partition at x = 4, both sides, with a door from y = 1.5 to 2.5.
    for (double side : {1.0, -1.0}) {
        const double x = 4 + 0.05 * side;
        auto part = [&](double y0, double y1, double z0, double z1) {
            if (side > 0)
                wall({x, y1, z0}, {x, y0, z0}, {x, y0, z1}, {x, y1, z1});
            else
                wall({x, y0, z0}, {x, y1, z0}, {x, y1, z1}, {x, y0, z1});
        };
        part(0, 1.5, 0, 3);
        part(2.5, 4, 0, 3);
        part(1.5, 2.5, 2.2, 3);
    }
    s.add_polygon(rect_z(1.8, 1.8, 2.2, 2.2, 2.99, false, lamp));
    return s;
}

// At the default tolerance (measured: +0.48% in the lit room, +1.35% in the
// one lit through the door; at 5e-2 the lit room reads +2.35%, within that
// tolerance).
TEST(Hierarchical, ClusteringGivesTheAnswerWithoutClustering) {
    HierarchicalOptions opt;
    opt.tolerance = 1e-2;
    Scene a = two_rooms(), b = two_rooms();
    auto with = solve(a, opt, 1.0);
    opt.clustering = false;
    auto without = solve(b, opt, 1.0);
    // Compare the mean radiosity of the floor in each room.
    for (auto [x0, x1] : {std::pair{0.0, 4.0}, std::pair{4.0, 8.0}}) {
        const double c = floor_mean(*with, x0, x1), n = floor_mean(*without, x0, x1);
        EXPECT_GT(n, 0);
        EXPECT_NEAR(c, n, 0.02 * n) << x0;
    }
    EXPECT_GT(with->r.stats.cluster_links, 0u);
}

// Closed lit rooms side by side (0.3 m apart): light stays in each room, so
// three rooms need three times one room's links, and read what it reads.
// The clusters of the rooms next door are culled by the walls between
// (link_estimate.h), not split down to surfaces that rays then find hidden.
TEST(Hierarchical, ClosedRoomsSideBySideCostAndReadWhatOneRoomDoes) {
    auto rooms = [](int n) {
        Scene s;
        const int w = grey(s, "w", 0.6), lamp = grey(s, "lamp", 0.0, 100.0);
        for (int k = 0; k < n; ++k) {
            const double x = 2.3 * k;
            s.add_box({x, 0, 0}, {x + 2, 2, 2}, w, true, "room");
            s.add_polygon(rect_z(x + 0.8, 0.8, x + 1.2, 1.2, 1.99, false, lamp));
        }
        HierarchicalOptions opt;
        opt.tolerance = 5e-2;
        return solve(s, opt, 1.0);
    };
    const auto one = rooms(1), three = rooms(3);
    const double want = floor_mean(*one, 0, 2);
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(floor_mean(*three, 2.3 * k, 2.3 * k + 2), want, 1e-2 * want) << k;
    EXPECT_GT(three->r.stats.culled_links, 0u);
    EXPECT_LT(double(three->r.stats.links), 3.15 * double(one->r.stats.links));
    EXPECT_LT(double(three->r.stats.leaves), 3.15 * double(one->r.stats.leaves));
}

// A lamp over a floor with a black square between: the floor's umbra, the
// points from which the square hides the whole lamp ([0.54, 1.46]² here), gets
// no light at all. Before a lamp's link needed a clear shaft to stay above
// the resolution area, input elements across the umbra's edge kept links
// whose four deciding rays all met the square while an estimating ray saw
// the lamp, and push-pull spread that light into the umbra (the Cornell
// box's floor in the short block's shadow read 33-61% too bright).
TEST(Hierarchical, AnUmbraGetsNoLight) {
    Scene s;
    const int floor = grey(s, "floor", 0.5), black = grey(s, "black", 0.0, 0.0, true);
    const int lamp = grey(s, "lamp", 0.0, 100.0);
    s.add_polygon(rect_z(0, 0, 2, 2, 0, true, floor));
    s.add_polygon(rect_z(0.72, 0.72, 1.28, 1.28, 0.5, true, black));
    s.add_polygon(rect_z(0.9, 0.9, 1.1, 1.1, 1.0, false, lamp));
    HierarchicalOptions opt;
    opt.resolution_area = 0.004;
    const auto out = solve(s, opt, 1.0);
    const PatchMesh& m = out->r.leaves;
    size_t umbra = 0, lit = 0;
    double leaked = 0, umbra_area = 0;
    for (size_t p = 0; p < m.size(); ++p) {
        if (m.material[p] != floor) continue;
        bool inside = true;
        for (int k = 0; k < 3; ++k) {
            const Vec3& v = m.positions[m.tri[3 * p + size_t(k)]];
            inside = inside && v.x >= 0.54 && v.x <= 1.46 && v.y >= 0.54 && v.y <= 1.46;
        }
        const double H = out->r.solution.irradiance[p].sum() / 3;
        if (inside) {
            ++umbra;
            umbra_area += m.area[p];
            leaked = std::max(leaked, H);
        } else if (H > 0) {
            ++lit;
        }
    }
    EXPECT_GT(umbra_area, 0.1);  // of the umbra's 0.85 m² (leaves across its edge are not counted)
    EXPECT_GT(lit, 10u);
    EXPECT_EQ(leaked, 0.0);
}

// The same links, factors and radiosities with one thread as with all.
TEST(Hierarchical, SameAnswerForAnyThreadCount) {
    HierarchicalOptions opt;
    opt.tolerance = 5e-2;
    Scene a = two_rooms(), b = two_rooms();
    std::unique_ptr<Solved> one;
    {
        tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
        one = solve(a, opt, 1.0);
    }
    auto all = solve(b, opt, 1.0);
    ASSERT_EQ(one->r.leaves.size(), all->r.leaves.size());
    EXPECT_EQ(one->r.stats.links, all->r.stats.links);
    for (size_t p = 0; p < one->r.leaves.size(); ++p)
        ASSERT_EQ(one->r.solution.radiosity[p].r, all->r.solution.radiosity[p].r) << p;
}

// A black lamp reflects none of the light it takes, but it absorbs it, and
// the energy balance counts that. A 1 m square lamp (exitance 1, facing
// down, black) 1 m over a 4 m grey floor (rho 0.5) in the open: the floor's
// radiosity is rho F(x -> lamp), so by reciprocity the lamp takes
// int rho F(x -> lamp)^2 dA (midpoint quadrature on a 600^2 grid, which
// halving changes below 1e-5). Measured: +0.58%, the balance 0.47%. Before
// a black receiver's links were held to the tolerance of the mean they carry,
// they stayed as first linked: +20%.
TEST(Hierarchical, ABlackLampAbsorbsWhatTheFloorSendsIt) {
    Scene s;
    const int w = grey(s, "w", 0.5);
    const int lamp = grey(s, "lamp", 0.0, 1.0);
    s.add_polygon(rect_z(-2, -2, 2, 2, 0, true, w));
    s.add_polygon(rect_z(-0.5, -0.5, 0.5, 0.5, 1, false, lamp));
    const Vec3 corners[4] = {{-0.5, -0.5, 1}, {-0.5, 0.5, 1}, {0.5, 0.5, 1}, {0.5, -0.5, 1}};
    const int n = 600;
    const double step = 4.0 / n;
    double exact = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const Vec3 x{-2 + (i + 0.5) * step, -2 + (j + 0.5) * step, 0};
            const double F = point_to_polygon_factor(x, {0, 0, 1}, corners, 4);
            exact += 0.5 * F * F * step * step;
        }
    HierarchicalOptions opt;
    opt.tolerance = 1e-2;
    auto out = solve(s, opt, 1.0);
    const PatchMesh& m = out->r.leaves;
    double taken = 0;
    for (size_t p = 0; p < m.size(); ++p)
        if (m.material[p] == lamp) taken += m.area[p] * out->r.solution.irradiance[p].sum() / 3;
    std::printf("black lamp takes %.6f W (exact %.6f, %+.2f%%), balance %.3f%%, %zu leaves\n",
                taken, exact, 100 * (taken - exact) / exact, 100 * out->r.energy.rel_error,
                m.size());
    EXPECT_NEAR(taken, exact, 2e-2 * exact);
    EXPECT_LT(out->r.energy.rel_error, 1e-2);
}

// A tighter tolerance refines more; a floor lit by a far small lamp (smooth
// light) stays coarser than one lit from close by.
TEST(Hierarchical, RefinementFollowsTheTolerance) {
    auto lit_floor = [](double height, double tol) {
        Scene s = lamp_over_floor(height);
        HierarchicalOptions opt;
        opt.tolerance = tol;
        return solve(s, opt, 4.0)->r.stats.leaves;
    };
    EXPECT_GT(lit_floor(1.0, 3e-3), 2 * lit_floor(1.0, 3e-2));
    EXPECT_GT(lit_floor(0.5, 1e-2), 2 * lit_floor(20.0, 1e-2));
}

// At the resolution area a receiver is split no further, whatever its
// links' error (the pipeline sets it to the uniform mesh's default patch
// area): a floor lit from close by keeps leaves of at least a quarter of it,
// and gathers, as the unbounded refinement does, the lamp's power times its
// factor to the floor (Howell B-3 at the lamp's points, by corners). With
// row normalisation's old variance the floor gathered 45% too little: the
// leaves whose 64 rays all missed the small lamp had their rows scaled to 0.
TEST(Hierarchical, TheResolutionAreaEndsTheReceiversSplits) {
    auto lit_floor = [](double resolution) {
        Scene s = lamp_over_floor(0.5);
        HierarchicalOptions opt;
        opt.resolution_area = resolution;
        return solve(s, opt, 4.0);
    };
    const auto free = lit_floor(0), bounded = lit_floor(0.02);
    auto floor_stats = [](const Solved& x, double& smallest, double& gathered) {
        const PatchMesh& m = x.r.leaves;
        smallest = HUGE_VAL;
        gathered = 0;
        for (size_t p = 0; p < m.size(); ++p) {
            if (m.material[p] != 0) continue;
            smallest = std::min(smallest, m.area[p]);
            gathered += m.area[p] * x.r.solution.irradiance[p].sum() / 3;
        }
    };
    double small_free, small_bounded, power_free, power_bounded;
    floor_stats(*free, small_free, power_free);
    floor_stats(*bounded, small_bounded, power_bounded);
    EXPECT_LT(small_free, 0.02 / 4);  // the lamp's near field refines below it unbounded
    EXPECT_GE(small_bounded, 0.02 / 4 * (1 - 1e-9));
    EXPECT_LT(bounded->r.stats.leaves, free->r.stats.leaves / 2);
    // F(lamp -> floor) by the midpoint rule over the lamp (200 x 200 points).
    constexpr int kN = 200;
    double f = 0;
    for (int i = 0; i < kN; ++i)
        for (int j = 0; j < kN; ++j) {
            const double x = 1.9 + 0.2 * (i + 0.5) / kN, y = 1.9 + 0.2 * (j + 0.5) / kN;
            for (const double a : {x, 4 - x})
                for (const double b : {y, 4 - y})
                    f += test::howell_point_corner_rectangle(a, b, 0.5);
        }
    const double exact = 100 * 0.04 * f / (kN * kN);  // 3.805 W (F = 0.9513)
    EXPECT_NEAR(power_free, exact, 1e-2 * exact);
    EXPECT_NEAR(power_bounded, exact, 1e-2 * exact);
    EXPECT_EQ(bounded->r.stats.resolution_area, 0.02);
}

TEST(Hierarchical, SaysWhenThePassLimitEndedTheRefinement) {
    // A lamp over a floor refines over several passes: one pass is not
    // enough, and the stats (report.json's hierarchy.refinement_done) say so.
    auto lit_floor = [](int passes) {
        Scene s = lamp_over_floor(1.0);
        HierarchicalOptions opt;
        opt.max_passes = passes;
        return solve(s, opt, 4.0)->r.stats;
    };
    const HierarchicalStats cut = lit_floor(1), whole = lit_floor(12);
    EXPECT_FALSE(cut.refinement_done);
    EXPECT_TRUE(whole.refinement_done);
    EXPECT_LT(whole.passes, 12);
}

}  // namespace
TEST(Hierarchical, MeanFreePathIsCauchysAndTheSameForOneRoomOrNine) {
    // The coarse mesh's scale (pipeline: a quarter of the mean free path):
    // in a closed convex room the mean chord of cosine rays is 4V/S (Cauchy),
    // 2.4 m in 4 x 4 x 3 m and 2/3 of the side in a cube; nine copies of the
    // room side by side give the one room's, where a tenth of the scene's
    // diagonal (the rule before) grew with the building.
    auto rooms = [](int n, double side_x, double side_y, double h) {
        Scene s;
        const int m = grey(s, "wall", 0.5);
        for (int k = 0; k < n; ++k) {
            const Vec3 o{(k % 3) * (side_x + 0.3), (k / 3) * (side_y + 0.3), 0};
            s.add_box(o, o + Vec3(side_x, side_y, h), m, true, "room");
        }
        MeshingOptions mo;
        mo.max_patch_area = 0.5;
        return mesh_scene(s, mo);
    };
    const PatchMesh one = rooms(1, 4, 4, 3), nine = rooms(9, 4, 4, 3), cube = rooms(1, 1, 1, 1);
    const double l1 = mean_free_path(SceneGeometry(one), 4096, 1),
                 l9 = mean_free_path(SceneGeometry(nine), 4096, 1),
                 lc = mean_free_path(SceneGeometry(cube), 4096, 1);
    // Measured: 2.409, 2.391, 0.664 (4096 rays; the chords spread widely, to
    // about 1% of the mean).
    EXPECT_NEAR(l1, 2.4, 0.05);
    EXPECT_NEAR(l9, 2.4, 0.05);
    EXPECT_NEAR(lc, 2.0 / 3, 0.015);
}

}  // namespace radsim
