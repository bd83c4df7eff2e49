// Form factors against the closed forms of Howell's catalogue of view factors
// (A Catalog of Radiation Heat Transfer Configuration Factors, 3rd ed.).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/progress.h"
#include "core/sampling.h"
#include "core/scene_reader.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/radiosity/form_factor_stages.h"
#include "solvers/radiosity/form_factors.h"
#include "solvers/radiosity/near_pairs.h"
#include "solvers/radiosity/radiosity_solver.h"
#include "test_util.h"

using namespace radsim;

namespace {

// Howell C-11: parallel, directly opposed rectangles a x b at distance c.
double parallel_rectangles(double a, double b, double c) {
    double X = a / c, Y = b / c;
    double x1 = std::sqrt(1 + X * X), y1 = std::sqrt(1 + Y * Y);
    return 2 / (M_PI * X * Y) *
           (std::log(std::sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y))) +
            X * y1 * std::atan(X / y1) + Y * x1 * std::atan(Y / x1) - X * std::atan(X) -
            Y * std::atan(Y));
}

// Howell C-14: rectangles with a common edge of length l at 90°; from the
// rectangle of width w to the one of height h.
double perpendicular_rectangles(double l, double w, double h) {
    double W = w / l, H = h / l, HW = std::sqrt(H * H + W * W);
    double a = (1 + W * W) * (1 + H * H) / (1 + W * W + H * H);
    double b = std::pow(W * W * (1 + W * W + H * H) / ((1 + W * W) * (W * W + H * H)), W * W);
    double c = std::pow(H * H * (1 + H * H + W * W) / ((1 + H * H) * (H * H + W * W)), H * H);
    return 1 / (M_PI * W) *
           (W * std::atan(1 / W) + H * std::atan(1 / H) - HW * std::atan(1 / HW) +
            0.25 * std::log(a * b * c));
}

struct TwoRects {
    Scene scene;
    PatchMesh mesh;
    std::vector<int> first, second;  // patches of each rectangle
    double area1 = 0;
};

// Rectangle 1 on z = 0 facing up (x in [0,a], y in [0,b]); rectangle 2
// either parallel at z = c facing down, or perpendicular on x = 0 facing +x.
TwoRects make_pair(double a, double b, double c, bool perpendicular, double patch_area,
                   bool emit2) {
    TwoRects t;
    int m1 = test::grey(t.scene, "one", 0.5);
    int m2 = test::grey(t.scene, "two", 0.5, emit2 ? 1.0 : 0.0);
    t.scene.add_polygon(test::rect_z(0, 0, a, b, 0, true, m1));
    InputPolygon p;
    p.material = m2;
    p.origin = "two";
    if (perpendicular)
        p.vertices = {{0, 0, 0}, {0, b, 0}, {0, b, c}, {0, 0, c}};  // on x = 0, normal +x
    else
        p.vertices = {{0, 0, c}, {0, b, c}, {a, b, c}, {a, 0, c}};  // facing down
    t.scene.add_polygon(p);
    MeshingOptions mo;
    mo.max_patch_area = patch_area;
    t.mesh = mesh_scene(t.scene, mo);
    for (size_t i = 0; i < t.mesh.size(); ++i) {
        (t.mesh.material[i] == m1 ? t.first : t.second).push_back(int(i));
        if (t.mesh.material[i] == m1) t.area1 += t.mesh.area[i];
    }
    return t;
}

// sum_j G_rj over the patches j of material `material`: A_r F_{r -> material}.
double factor_to(const PatchMesh& mesh, const FormFactors& ff, size_t r, int material) {
    double g = 0;
    for (Eigen::SparseMatrix<float, Eigen::RowMajor, int>::InnerIterator it(ff.G, int(r)); it; ++it)
        if (mesh.material[size_t(it.col())] == material) g += it.value();
    return g;
}

double factor_between(const TwoRects& t, const FormFactors& ff) {
    double g = 0;
    for (int i : t.first)
        for (Eigen::SparseMatrix<float, Eigen::RowMajor, int>::InnerIterator it(ff.G, i); it; ++it)
            if (t.mesh.material[it.col()] != t.mesh.material[i]) g += it.value();
    return g / t.area1;
}

}  // namespace

TEST(PointPolygon, CornerOfParallelRectangle) {
    for (double c : {0.1, 0.5, 1.0, 3.0}) {
        Vec3 v[4] = {{0, 0, c}, {0, 2, c}, {1, 2, c}, {1, 0, c}};  // facing down
        double f = point_to_polygon_factor({0, 0, 0}, {0, 0, 1}, v, 4);
        EXPECT_NEAR(f, test::howell_point_corner_rectangle(1, 2, c), 1e-12) << "c = " << c;
    }
}

TEST(PointPolygon, UnderBesideAndStraddling) {
    // Under the centre: four corner factors.
    Vec3 v[4] = {{-1, -1, 1}, {-1, 1, 1}, {1, 1, 1}, {1, -1, 1}};
    EXPECT_NEAR(point_to_polygon_factor({0, 0, 0}, {0, 0, 1}, v, 4),
                4 * test::howell_point_corner_rectangle(1, 1, 1), 1e-12);
    // Beside: the point under (3, 0) sees the strip x in [-1, 1] as the difference of two
    // rectangles.
    double beside = 2 * (test::howell_point_corner_rectangle(4, 1, 1) -
                         test::howell_point_corner_rectangle(2, 1, 1));
    EXPECT_NEAR(point_to_polygon_factor({3, 0, 0}, {0, 0, 1}, v, 4), beside, 1e-12);
    // Behind the emitter: nothing.
    EXPECT_EQ(point_to_polygon_factor({0, 0, 2}, {0, 0, -1}, v, 4), 0.0);
    // A polygon crossing the point's horizon: the vertical receiver at the plane z = 1 edge
    // sees half of a polygon symmetric about its tangent plane, i.e. the clipped half.
    // Reference: the kernel cos cos / (pi r²) integrated by the midpoint rule over the visible
    // half.
    Vec3 w[4] = {{-1, -1, 1}, {-1, 1, 1}, {1, 1, 1}, {1, -1, 1}};
    double half = point_to_polygon_factor({0, 0, 0}, {1, 0, 0}, w, 4);
    const int N = 1000;
    double sum = 0;
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < 2 * N; ++j) {
            double x = (i + 0.5) / N, y = -1 + (j + 0.5) / N, r2 = x * x + y * y + 1;
            sum += (x / std::sqrt(r2)) * (1 / std::sqrt(r2)) / (M_PI * r2) / (double(N) * N);
        }
    EXPECT_NEAR(half, sum, 1e-5);
    // Touching: a point a micrometre below an emitter's centre sees almost all of it.
    EXPECT_NEAR(point_to_polygon_factor({0, 0, 1 - 1e-6}, {0, 0, 1}, v, 4), 1.0, 1e-5);
}

class RectanglePairs : public ::testing::TestWithParam<std::tuple<double, double, double, bool>> {};

TEST_P(RectanglePairs, AccurateKernelWithinOnePercent) {
    auto [a, b, c, perp] = GetParam();
    double exact = perp ? perpendicular_rectangles(b, a, c) : parallel_rectangles(a, b, c);
    TwoRects t = make_pair(a, b, c, perp, a * b / 40, true);
    SceneGeometry geo(t.mesh);
    FormFactorOptions opt;
    opt.rays_per_patch = 256;
    FormFactors ff = compute_form_factors(geo, opt);
    double f = factor_between(t, ff);
    EXPECT_NEAR(f, exact, 0.01 * exact)
        << "a=" << a << " b=" << b << " c=" << c << (perp ? " perpendicular" : " parallel");
}

TEST_P(RectanglePairs, HemisphereEstimatorWithinItsError) {
    auto [a, b, c, perp] = GetParam();
    double exact = perp ? perpendicular_rectangles(b, a, c) : parallel_rectangles(a, b, c);
    TwoRects t = make_pair(a, b, c, perp, a * b / 30, false);
    SceneGeometry geo(t.mesh);
    FormFactorOptions opt;
    opt.rays_per_patch = 4000;
    opt.skip_unlit = false;  // nothing emits: the rows themselves are under test
    FormFactors ff = compute_form_factors(geo, opt);
    double f = factor_between(t, ff);
    // Binomial error of the pooled estimate from both sides, 5 sigma.
    double n = 4000.0 * t.first.size();
    double sigma = std::sqrt(exact * (1 - exact) / n);
    EXPECT_NEAR(f, exact, 5 * sigma + 1e-4) << "a=" << a << " b=" << b << " c=" << c;
}

INSTANTIATE_TEST_SUITE_P(
    Howell, RectanglePairs,
    ::testing::Values(std::make_tuple(1.0, 1.0, 1.0, false), std::make_tuple(2.0, 1.0, 0.5, false),
                      std::make_tuple(1.0, 3.0, 4.0, false), std::make_tuple(0.2, 0.2, 0.05, false),
                      std::make_tuple(1.0, 1.0, 1.0, true), std::make_tuple(2.0, 1.0, 0.5, true),
                      std::make_tuple(0.5, 2.0, 3.0, true)));

TEST(FormFactors, ReciprocityByConstruction) {
    TwoRects t = make_pair(1, 1, 1, true, 0.05, true);
    SceneGeometry geo(t.mesh);
    FormFactors ff = compute_form_factors(geo, FormFactorOptions{});
    Eigen::SparseMatrix<float, Eigen::RowMajor, int> T = ff.G.transpose();
    EXPECT_LT((ff.G - T).norm(), 1e-7 * ff.G.norm());
}

TEST(FormFactors, ClosedSphereRowsSumToOne) {
    PatchMesh mesh = test::closed_icosphere_mesh();
    SceneGeometry geo(mesh);
    EXPECT_TRUE(geo.convex());
    // Nothing emits here, so by default no row would be computed (no light
    // reaches any patch); the geometry of the rows is what is tested.
    FormFactorOptions fo;
    fo.skip_unlit = false;
    FormFactors ff = compute_form_factors(geo, fo);
    for (size_t i = 0; i < mesh.size(); ++i) {
        EXPECT_EQ(ff.escape[i], 0.0);
        EXPECT_NEAR(ff.row_sum[i], 1.0, 1e-6) << "row " << i;
    }
}

// The closed-form kernel for near and touching pairs (near_pairs.h): each
// rectangle is one region of two triangles, every cross pair is near, and
// the sum of the pair factors is A_1 F_12 of Howell's closed forms. The
// kernel's 64 quadrature points leave a seed-to-seed spread of about 1.3% at
// 0.05 m between 1 m squares; the mean of 16 seeds (0.3%) is held to 1%.
class NearPairs : public ::testing::TestWithParam<std::tuple<double, double, double, bool>> {};

TEST_P(NearPairs, PairFactorsSumToHowell) {
    auto [a, b, c, perp] = GetParam();
    double exact = perp ? perpendicular_rectangles(b, a, c) : parallel_rectangles(a, b, c);
    TwoRects t = make_pair(a, b, c, perp, 10 * a * b, false);
    SceneGeometry geo(t.mesh);
    auto near = find_near_pairs(geo);
    constexpr int kSeeds = 16;
    double g = 0;
    for (int i : t.first) {
        ASSERT_EQ(near[size_t(i)].size(), t.second.size()) << "every patch across is near";
        for (int j : near[size_t(i)]) {
            EXPECT_TRUE(std::binary_search(near[size_t(j)].begin(), near[size_t(j)].end(), i))
                << "symmetric";
            for (uint64_t seed = 1; seed <= kSeeds; ++seed)
                g += near_pair_factor(geo, i, j, 64, 4, seed) / kSeeds;
        }
    }
    for (int i : t.first)
        for (int j : t.first)
            EXPECT_FALSE(std::binary_search(near[size_t(i)].begin(), near[size_t(i)].end(), j));
    EXPECT_NEAR(g / t.area1, exact, 0.01 * exact) << "a=" << a << " b=" << b << " c=" << c;
}

INSTANTIATE_TEST_SUITE_P(Howell, NearPairs,
                         ::testing::Values(std::make_tuple(1.0, 1.0, 1.0, true),
                                           std::make_tuple(2.0, 1.0, 0.5, true),
                                           std::make_tuple(1.0, 1.0, 0.05, false),
                                           std::make_tuple(1.0, 1.0, 0.5, false)));

TEST(NearPairs, SwitchedOnTheMatrixStaysBalancedAndSymmetric) {
    // A closed unit cube (Cornell-like corners everywhere): rows sum to 1 with
    // the near kernel too, and A_i F_ij = A_j F_ji.
    Scene s;
    int m = test::grey(s, "wall", 0.5);
    s.add_box({0, 0, 0}, {1, 1, 1}, m, true, "cube");
    MeshingOptions mo;
    mo.max_patch_area = 0.02;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions opt;
    opt.rays_per_patch = 256;
    opt.skip_unlit = false;
    opt.near_pairs = true;
    FormFactors ff = compute_form_factors(geo, opt);
    EXPECT_GT(ff.near_pairs, mesh.size());
    Eigen::SparseMatrix<float, Eigen::RowMajor, int> T = ff.G.transpose();
    EXPECT_LT((ff.G - T).norm(), 1e-6 * ff.G.norm());
    for (size_t i = 0; i < mesh.size(); ++i)
        EXPECT_NEAR(ff.row_sum[i] + ff.back[i] + ff.escape[i], 1.0, 1e-3) << i;
}

TEST(FormFactors, AccurateKernelThroughAPartialShadow) {
    // A 1 x 1 m lamp at z = 1 facing down, half of it (x > 0.5) hidden by a black
    // sheet 0.1 mm below: from every point of the floor exactly the half x < 0.5
    // is visible (up to the sheet's 0.1 mm parallax), so each floor patch's
    // factor to the lamp is the closed form of that half, integrated over the patch.
    Scene s;
    int lamp = test::grey(s, "lamp", 0.0, 1.0), black = test::grey(s, "black", 0.0),
        floor = test::grey(s, "floor", 0.5);
    s.add_polygon(test::rect_z(0, 0, 1, 1, 1, false, lamp));
    s.add_polygon(test::rect_z(0.5, -0.5, 1.5, 1.5, 1 - 1e-4, false, black));
    s.add_polygon(test::rect_z(-1, -1, 2, 2, 0, true, floor));
    MeshingOptions mo;
    mo.max_patch_area = 0.05;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions opt;
    opt.rays_per_patch = 64;
    FormFactors ff = compute_form_factors(geo, opt);
    const Vec3 half[4] = {{0, 0, 1}, {0, 1, 1}, {0.5, 1, 1}, {0.5, 0, 1}};  // facing down
    double got = 0, exact = 0, worst = 0;
    for (size_t r = 0; r < mesh.size(); ++r) {
        if (mesh.material[r] != floor) continue;
        double g = factor_to(mesh, ff, r, lamp);
        double e = 0;
        const int N = 1024;
        for (int k = 0; k < N; ++k)
            e += point_to_polygon_factor(geo.sample_point(int(r), van_der_corput(uint32_t(k), 0),
                                                          sobol2(uint32_t(k), 0)),
                                         {0, 0, 1}, half, 4) /
                 N;
        got += g;
        exact += mesh.area[r] * e;
        if (e > 0.02) worst = std::max(worst, std::fabs(g / mesh.area[r] - e) / e);
    }
    // Measured: 2e-5 in total, 2% at the worst patch (the shadow rays' noise);
    // the shortcut this test caught was 7% and 43%.
    EXPECT_NEAR(got, exact, 0.005 * exact);
    EXPECT_LT(worst, 0.05) << "the worst floor patch in the partial shadow";
}

// A 1 m cube with a lamp under the middle of its ceiling and a hole of the
// lamp's size (0.2 m square) in the floor right below it.
Scene cube_with_hole(int& lamp) {
    Scene s;
    lamp = test::grey(s, "lamp", 0.0, 1.0);
    int wall = test::grey(s, "wall", 0.5);
    for (const InputPolygon& p :
         {test::rect_z(0, 0, 1, 0.4, 0, true, wall), test::rect_z(0, 0.6, 1, 1, 0, true, wall),
          test::rect_z(0, 0.4, 0.4, 0.6, 0, true, wall),
          test::rect_z(0.6, 0.4, 1, 0.6, 0, true, wall), test::rect_z(0, 0, 1, 1, 1, false, wall),
          test::rect_z(0.4, 0.4, 0.6, 0.6, 0.999, false, lamp)})
        s.add_polygon(p);
    const std::vector<std::vector<Vec3>> walls = {
        {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}},   // x = 0, facing +x
        {{1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}},   // x = 1
        {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}},   // y = 0
        {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}}};  // y = 1
    for (const auto& v : walls) {
        InputPolygon p;
        p.vertices = v;
        p.material = wall;
        p.origin = "wall";
        s.add_polygon(p);
    }
    return s;
}

// The form factors of cube_with_hole at 0.01 m² patches and `rays` per patch.
FormFactors cube_with_hole_factors(int rays, int& lamp, PatchMesh& mesh) {
    Scene s = cube_with_hole(lamp);
    MeshingOptions mo;
    mo.max_patch_area = 0.01;
    mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions opt;
    opt.rays_per_patch = rays;
    return compute_form_factors(geo, opt);
}

TEST(FormFactors, DirectLightOfAnAlmostClosedRoomIsNotRescaled) {
    // A 1 m cube with a lamp under the middle of its ceiling and a hole of the
    // lamp's size in the floor right below it: of the lamp's light exactly the
    // fraction F (Howell C-11, directly opposed squares) leaves through the hole,
    // the rest lands on the room's inner faces, so sum_r A_r F_{r->lamp} =
    // A_lamp (1 - F). At 16 rays per patch most lamp patches see no escaping ray;
    // the emitter rows' closed-scene rescaling must not take that as proof that
    // the room is closed (it once put most of the hole's share back).
    int lamp = -1;
    PatchMesh mesh;
    FormFactors ff = cube_with_hole_factors(16, lamp, mesh);
    double got = 0, lamp_area = 0;
    for (size_t r = 0; r < mesh.size(); ++r) {
        if (mesh.material[r] == lamp) {
            lamp_area += mesh.area[r];
            continue;
        }
        got += factor_to(mesh, ff, r, lamp);
    }
    const double hole = parallel_rectangles(0.2, 0.2, 0.999);
    ASSERT_GT(hole, 0.01);
    // Measured: off by 0.4% of the hole's share (5e-5 of the total); the
    // rescaling added 87% of it.
    EXPECT_NEAR(got, lamp_area * (1 - hole), 0.05 * hole * lamp_area)
        << "the hole's share is " << hole;
}

TEST(FormFactors, AccurateKernelUnderATableEdge) {
    // A 0.6 m square lamp at 2.5 m facing down and a 1 m square black table top
    // at 0.7 m, off centre: from a floor point the table hides an axis-aligned
    // rectangle of the lamp (its projection from the point onto the lamp's
    // plane), so the visible factor is F(lamp) - F(lamp ∩ projection), exact.
    // The floor patches along the table's shadow edges are partly lit and far
    // from the lamp: this is where the direct pass once measured visibility at
    // 4 points per receiver (a patch 3% lit came out 10x too bright).
    Scene s;
    int lamp = test::grey(s, "lamp", 0.0, 1.0), black = test::grey(s, "black", 0.0),
        floor = test::grey(s, "floor", 0.5);
    const double L0 = 0.7, L1 = 1.3, H = 2.5, T0x = 0.2, T0y = 0.5, T1x = 1.2, T1y = 1.5, h = 0.7;
    s.add_polygon(test::rect_z(L0, L0, L1, L1, H, false, lamp));
    s.add_polygon(test::rect_z(T0x, T0y, T1x, T1y, h, true, black));
    s.add_polygon(test::rect_z(-1, -1, 3, 3, 0, true, floor));
    MeshingOptions mo;
    mo.max_patch_area = 0.04;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions opt;
    opt.rays_per_patch = 64;
    FormFactors ff = compute_form_factors(geo, opt);
    auto visible = [&](const Vec3& p) {
        const Vec3 full[4] = {{L0, L0, H}, {L0, L1, H}, {L1, L1, H}, {L1, L0, H}};
        double f = point_to_polygon_factor(p, {0, 0, 1}, full, 4);
        // The table's shadow on the lamp's plane, seen from p: scaled by H / h about p.
        const double s_ = H / h;
        double x0 = std::max(L0, p.x + (T0x - p.x) * s_), x1 = std::min(L1, p.x + (T1x - p.x) * s_);
        double y0 = std::max(L0, p.y + (T0y - p.y) * s_), y1 = std::min(L1, p.y + (T1y - p.y) * s_);
        if (x0 < x1 && y0 < y1) {
            const Vec3 hid[4] = {{x0, y0, H}, {x0, y1, H}, {x1, y1, H}, {x1, y0, H}};
            f -= point_to_polygon_factor(p, {0, 0, 1}, hid, 4);
        }
        return f;
    };
    double got = 0, exact = 0, sq = 0, norm = 0;
    for (size_t r = 0; r < mesh.size(); ++r) {
        if (mesh.material[r] != floor) continue;
        const double g = factor_to(mesh, ff, r, lamp) / mesh.area[r];
        double e = 0;
        const int N = 1024;
        for (int k = 0; k < N; ++k)
            e += visible(geo.sample_point(int(r), van_der_corput(uint32_t(k), 3),
                                          sobol2(uint32_t(k), 5))) /
                 N;
        got += g * mesh.area[r];
        exact += e * mesh.area[r];
        sq += (g - e) * (g - e) * mesh.area[r];
        norm += e * e * mesh.area[r];
    }
    // Measured over seeds 1-4: total within 0.04%, per patch 1.5-1.7% (the
    // exact reference's own quadrature included); with 4 visibility points and
    // 16 coarse rays: +0.125% and 2.3%.
    EXPECT_NEAR(got, exact, 0.0008 * exact);
    EXPECT_LT(std::sqrt(sq / norm), 0.019) << "area-weighted relative RMS per floor patch";
}

// Rows too poorly measured to balance (fewer than 64 of their rays stayed in
// the scene: at 64 rays per patch, any row that saw the hole) are capped to
// what their own rays allow, A_i (1 - escape_i - back_i); the balancing that
// scales their neighbours must not lift them past it again.
TEST(FormFactors, PoorlyMeasuredRowsStayWithinTheirCapAfterBalancing) {
    int lamp = -1;
    PatchMesh mesh;
    FormFactors ff = cube_with_hole_factors(64, lamp, mesh);
    const int rays_per_patch = 64;
    size_t poor = 0, over = 0;
    double worst = 0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        const double share = 1 - ff.escape[i] - ff.back[i];
        if (mesh.material[i] == lamp || share * rays_per_patch >= 64) continue;
        ++poor;
        const double excess = ff.row_sum[i] - share;
        worst = std::max(worst, excess);
        over += excess > 1e-5;
    }
    ASSERT_GT(poor, 10u);
    EXPECT_EQ(over, 0u) << "of " << poor
                        << " poorly measured rows; worst row sum over its share by " << worst;
}

// A real export's rows of form factors never sum past conservation:
// row_i + back_i + escape_i <= 1 for every patch (light lands at most once),
// so the energy balance cannot hide an excess. On the FZK-Haus (IFC products
// passing through each other, lamps under ceilings) the quadratures and the
// balancing leave thousands of rows past 1 before they are bounded.
// The bundled real exports (IFC converted), at coarse patches and 64 rays:
// the FZK-Haus at 1 m², the Duplex at 4 m² (its furniture still makes 120k
// patches).
struct RealExport {
    const char* scene;
    double max_patch_area;
};
class RealExports : public ::testing::TestWithParam<RealExport> {};

TEST_P(RealExports, NoRowSumsPastConservationAndTheBalanceCloses) {
    Scene s = read_scene_file(test::source_path(GetParam().scene));
    MeshingOptions mo;
    mo.max_patch_area = GetParam().max_patch_area;
    PatchMesh mesh = mesh_scene(s, mo);
    SceneGeometry geo(mesh);
    FormFactorOptions opt;
    opt.rays_per_patch = 64;
    FormFactors ff = compute_form_factors(geo, opt);
    size_t over = 0;
    double worst = 0;
    for (size_t i = 0; i < mesh.size(); ++i) {
        const double total = ff.row_sum[i] + ff.back[i] + ff.escape[i];
        worst = std::max(worst, total);
        over += total > 1 + 1e-5;
    }
    EXPECT_EQ(over, 0u) << "of " << mesh.size() << " rows; the largest sums to " << worst;
    EXPECT_GT(ff.rows_over_one, 0u) << "the case no longer tests the bound";
    // The bounded matrix solves to a balance that closes: nothing created.
    SolveOptions so;
    RadiositySolution sol = solve_radiosity(mesh, ff, so);
    EnergyBalance eb = energy_balance(mesh, ff, sol.radiosity, sol.irradiance);
    EXPECT_EQ(eb.excess, 0.0);
    EXPECT_GE(eb.escaped, 0.0);
    EXPECT_LT(eb.rel_error, 1e-5) << "emitted " << eb.emitted << " absorbed " << eb.absorbed
                                  << " escaped " << eb.escaped;
}

INSTANTIATE_TEST_SUITE_P(Data, RealExports,
                         ::testing::Values(RealExport{"data/fzk-haus/scene.json", 1.0},
                                           RealExport{"data/duplex/scene.json", 4.0}),
                         [](const auto& info) {
                             return std::string(info.param.scene).find("duplex") !=
                                            std::string::npos
                                        ? std::string("Duplex")
                                        : std::string("FzkHaus");
                         });

// The command line's progress line (cli/progress_display.cpp) follows each
// stage of the form factors to its end: every stage reports its own work and
// ends with done == total. The rows no light reaches count as done (a dark
// room here, a fifth of the FZK-Haus, whose line stopped at 80% for the
// rest of the form factors); assembly and row balance, which reported nothing
// (the last 7 s of 50 there), are stages of their own.
TEST(FormFactors, EveryStageReportsItsWorkToTheEnd) {
    Scene s;
    const int wall = test::grey(s, "wall", 0.5), lamp = test::grey(s, "lamp", 0.0, 10.0);
    s.add_box({0, 0, 0}, {2, 2, 2}, wall, true, "lit room");
    s.add_polygon(test::rect_z(0.8, 0.8, 1.2, 1.2, 1.999, false, lamp));
    s.add_box({3, 0, 0}, {5, 2, 2}, wall, true, "dark room");
    MeshingOptions mo;
    mo.max_patch_area = 0.1;
    const PatchMesh mesh = mesh_scene(s, mo);
    const SceneGeometry geo(mesh);
    using namespace ff_detail;
    FormFactorOptions opt;
    FormFactors stats;  // as compute_form_factors drives the stages
    stats.escape.assign(mesh.size(), 0.0);
    stats.back.assign(mesh.size(), 0.0);
    std::atomic<size_t> rays{0};
    auto ended = [](const char* stage) {
        EXPECT_STREQ(progress().stage.load(), stage);
        EXPECT_GT(progress().total.load(), 0u) << stage;
        EXPECT_EQ(progress().done.load(), progress().total.load()) << stage;
    };
    const RowKinds kinds = classify_rows(geo, opt, stats);
    std::vector<std::vector<Entry>> entries = direct_pass(geo, opt, kinds, stats, rays);
    ended("direct light");
    HemisphereRows hemi = hemisphere_rows(geo, opt, kinds, 256, entries, stats, rays);
    ended("form factors");
    EXPECT_GT(stats.unlit_rows, mesh.size() / 3) << "the dark room has no rows";
    SpMat G;
    std::vector<uint8_t> closed;
    assemble(mesh, 256, hemi.rows, hemi.computed, entries, G, closed);
    ended("assembly");
    balance_rows(mesh, opt, kinds, hemi.computed, 256, G, closed, stats);
    ended("row balance");
    EXPECT_LT(stats.balance_iterations, 50) << "converged early: the rest counted at once";
    opt.balance = false;
    progress_begin("before", 0);
    balance_rows(mesh, opt, kinds, hemi.computed, 256, G, closed, stats);
    ended("row balance");
}
