// Chi-square goodness-of-fit tests of the sampling routines (as pbrt-v4's
// Chi2Test and Mitsuba's ChiSquareTest): bin the domain, compare the counts
// with the expected numbers by Pearson's statistic, pool bins expecting fewer
// than 5, and reject when the p-value falls below a Šidák-corrected
// threshold, so the whole file fails by chance with probability <= 1%.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "core/patches.h"
#include "core/photometry.h"
#include "core/sampling.h"
#include "solvers/lights/light_sampler.h"

namespace radsim {
namespace {

// ---- chi-square distribution ----------------------------------------------

// Regularized upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a): the series for
// P below x < a + 1, Lentz's continued fraction above (Numerical Recipes §6.2).
double gamma_q(double a, double x) {
    if (x <= 0) return 1.0;
    const double lg = std::lgamma(a);
    if (x < a + 1) {
        double sum = 1.0 / a, term = sum;
        for (int n = 1; n < 10000; ++n) {
            term *= x / (a + n);
            sum += term;
            if (std::fabs(term) < std::fabs(sum) * 1e-16) break;
        }
        return 1.0 - sum * std::exp(-x + a * std::log(x) - lg);
    }
    const double tiny = 1e-300;
    double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        double an = -i * (i - a);
        b += 2;
        d = an * d + b;
        if (std::fabs(d) < tiny) d = tiny;
        c = b + an / c;
        if (std::fabs(c) < tiny) c = tiny;
        d = 1 / d;
        double del = d * c;
        h *= del;
        if (std::fabs(del - 1) < 1e-16) break;
    }
    return std::exp(-x + a * std::log(x) - lg) * h;
}

// P(X >= stat) for X ~ chi²(dof).
double chi2_survival(double stat, int dof) { return gamma_q(0.5 * dof, 0.5 * stat); }

struct Chi2Result {
    double stat = 0, p = 0;
    int dof = 0;
    bool impossible = false;  // a count in a bin that expects nothing
};

// Pearson's statistic over bins; bins expecting fewer than 5 are pooled (pbrt).
Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected) {
    Chi2Result r;
    std::vector<size_t> order(observed.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return expected[a] < expected[b]; });
    double pooled_obs = 0, pooled_exp = 0;
    int bins = 0;
    for (size_t i : order) {
        if (expected[i] <= 0) {
            if (observed[i] > 0) r.impossible = true;
        } else if (expected[i] < 5 || (pooled_exp > 0 && pooled_exp < 5)) {
            pooled_obs += observed[i];
            pooled_exp += expected[i];
        } else {
            r.stat += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
            ++bins;
        }
    }
    if (pooled_exp > 0) {
        r.stat += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        ++bins;
    }
    r.dof = bins - 1;
    r.p = r.dof > 0 ? chi2_survival(r.stat, r.dof) : 1.0;
    return r;
}

// Šidák: the per-test level that keeps the family-wise level at 1% over the
// chi-square tests of this file (those expected to pass).
constexpr int kChi2Tests = 6;
const double kAlpha = 1 - std::pow(1 - 0.01, 1.0 / kChi2Tests);

void expect_fit(const char* what, const std::vector<double>& obs, const std::vector<double>& expd) {
    Chi2Result r = chi2_test(obs, expd);
    std::printf("[ chi2     ] %-34s stat %10.2f  dof %4d  p = %.4f  (threshold %.2e)\n", what,
                r.stat, r.dof, r.p, kAlpha);
    EXPECT_FALSE(r.impossible) << what << ": samples in a bin of zero probability";
    EXPECT_GT(r.p, kAlpha) << what << ": chi² = " << r.stat << " with " << r.dof << " dof";
}

TEST(ChiSquare, DistributionMatchesClosedForms) {
    // chi²(2): survival e^{-x/2}; chi²(1): erfc(sqrt(x/2)).
    for (double x : {0.1, 1.0, 3.0, 10.0, 40.0}) {
        EXPECT_NEAR(chi2_survival(x, 2), std::exp(-x / 2),
                    1e-12 * std::max(1.0, std::exp(-x / 2)) + 1e-15);
        EXPECT_NEAR(chi2_survival(x, 1), std::erfc(std::sqrt(x / 2)), 1e-10);
    }
    // Median of chi²(100) is about 99.33.
    EXPECT_NEAR(chi2_survival(99.334, 100), 0.5, 1e-3);
}

// ---- cosine-weighted hemisphere --------------------------------------------

constexpr int kNCos = 12, kNPhi = 24;

std::vector<double> hemisphere_counts(bool cosine, size_t n, uint64_t seed) {
    std::vector<double> obs(kNCos * kNPhi, 0.0);
    Rng rng(seed);
    for (size_t s = 0; s < n; ++s) {
        Vec3 d;
        double u1 = rng.uniform(), u2 = rng.uniform();
        if (cosine) {
            d = sample_cosine_hemisphere(u1, u2);
        } else {  // uniform hemisphere: the wrong distribution, to show the test has power
            double z = u1, r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * u2;
            d = {r * std::cos(phi), r * std::sin(phi), z};
        }
        double phi = std::atan2(d.y, d.x);
        if (phi < 0) phi += 2 * kPi;
        int ic = std::min(kNCos - 1, int(d.z * kNCos));
        int ip = std::min(kNPhi - 1, int(phi / (2 * kPi) * kNPhi));
        obs[size_t(ic * kNPhi + ip)] += 1;
    }
    return obs;
}

std::vector<double> cosine_expected(size_t n) {
    // P(cos θ in [c0, c1], φ in a bin) = (c1² - c0²) / kNPhi for the density cos θ / π.
    std::vector<double> e(kNCos * kNPhi);
    for (int ic = 0; ic < kNCos; ++ic) {
        double c0 = double(ic) / kNCos, c1 = double(ic + 1) / kNCos;
        for (int ip = 0; ip < kNPhi; ++ip)
            e[size_t(ic * kNPhi + ip)] = double(n) * (c1 * c1 - c0 * c0) / kNPhi;
    }
    return e;
}

TEST(CosineHemisphere, ChiSquareInCosThetaAndPhi) {
    const size_t n = 1000000;
    expect_fit("cosine hemisphere (cos θ, φ)", hemisphere_counts(true, n, 7), cosine_expected(n));
}

TEST(CosineHemisphere, ChiSquareRejectsUniformHemisphere) {
    const size_t n = 200000;
    Chi2Result r = chi2_test(hemisphere_counts(false, n, 11), cosine_expected(n));
    std::printf("[ chi2     ] %-34s stat %10.2f  dof %4d  p = %.3g (must be tiny)\n",
                "uniform vs cosine (power)", r.stat, r.dof, r.p);
    EXPECT_LT(r.p, 1e-12);
}

TEST(CosineHemisphere, UnitLengthUpperHemisphereAndPdf) {
    Rng rng(3);
    for (int i = 0; i < 10000; ++i) {
        Vec3 d = sample_cosine_hemisphere(rng.uniform(), rng.uniform());
        EXPECT_NEAR(length(d), 1.0, 1e-12);
        EXPECT_GE(d.z, 0.0);
    }
    EXPECT_DOUBLE_EQ(cosine_hemisphere_pdf(1.0), kInvPi);
    EXPECT_EQ(cosine_hemisphere_pdf(-0.1), 0.0);
}

// ---- uniform triangle sampling ---------------------------------------------

// Barycentrics of p in triangle (a, b, c), from signed sub-areas.
void barycentric(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p, double& ba, double& bb,
                 double& bc) {
    Vec3 n = cross(b - a, c - a);
    double inv = 1 / dot(n, n);
    ba = dot(cross(b - p, c - p), n) * inv;
    bb = dot(cross(c - p, a - p), n) * inv;
    bc = 1 - ba - bb;
}

TEST(TriangleSampling, ChiSquareOverEqualAreaSubTriangles) {
    // The triangle cut into k² congruent sub-triangles (k(k+1)/2 upright,
    // k(k-1)/2 inverted), each of probability 1/k².
    const int k = 10;
    const size_t n = 1000000;
    const Vec3 a{0.3, -1.0, 2.0}, b{2.5, 0.4, 1.0}, c{-0.7, 1.9, 0.2};  // scalene, not axis-aligned
    std::vector<double> obs(size_t(2 * k * k), 0.0), expd(size_t(2 * k * k), 0.0);
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
            if (i + j <= k - 1) expd[size_t((i * k + j) * 2 + 1)] = double(n) / (k * k);  // upright
            if (i + j <= k - 2)
                expd[size_t((i * k + j) * 2 + 0)] = double(n) / (k * k);  // inverted
        }
    Rng rng(5);
    for (size_t s = 0; s < n; ++s) {
        Vec3 p = triangle_point(a, b, c, rng.uniform(), rng.uniform());
        double ba, bb, bc;
        barycentric(a, b, c, p, ba, bb, bc);
        ASSERT_GT(ba, -1e-9);
        ASSERT_GT(bb, -1e-9);
        ASSERT_GT(bc, -1e-9);
        int i = std::clamp(int(ba * k), 0, k - 1), j = std::clamp(int(bb * k), 0, k - 1);
        int l = std::clamp(int(bc * k), 0, k - 1);
        bool upright = i + j + l == k - 1;
        obs[size_t((i * k + j) * 2 + (upright ? 1 : 0))] += 1;
    }
    expect_fit("triangle_point (sub-triangles)", obs, expd);
}

// ---- emitter selection -----------------------------------------------------

// A flat mesh of independent triangles (just what the light sampler reads).
PatchMesh triangle_mesh(const std::vector<std::array<Vec3, 3>>& tris,
                        const std::vector<Rgb>& exitance) {
    PatchMesh m;
    for (size_t t = 0; t < tris.size(); ++t) {
        uint32_t base = uint32_t(m.positions.size());
        for (const Vec3& v : tris[t]) m.positions.push_back(v);
        m.tri.insert(m.tri.end(), {base, base + 1, base + 2});
        Vec3 nrm = cross(tris[t][1] - tris[t][0], tris[t][2] - tris[t][0]);
        m.area.push_back(0.5 * length(nrm));
        m.normal.push_back(normalize(nrm));
        m.centroid.push_back((tris[t][0] + tris[t][1] + tris[t][2]) / 3.0);
        m.reflectance.push_back(Rgb(0.5));
        m.exitance.push_back(exitance[t]);
        m.material.push_back(0);
        m.region.push_back(int(t));
        m.twin.push_back(-1);
        m.is_twin.push_back(0);
        m.geom_patch.push_back(uint32_t(t));
    }
    m.build_vertex_adjacency();
    return m;
}

PatchMesh mixed_emitters() {
    std::vector<std::array<Vec3, 3>> tris;
    const double scale[7] = {1.0, 0.5, 2.0, 1.0, 0.25, 3.0, 1.5};
    for (int i = 0; i < 7; ++i) {
        double s = scale[i];
        tris.push_back({Vec3{double(i), 0, 0}, Vec3{i + s, 0, 0}, Vec3{double(i), s, 0}});
    }
    std::vector<Rgb> m = {Rgb(1.0),  Rgb(0.0),           Rgb(3, 0.5, 0.1), Rgb(0.0),
                          Rgb(10.0), Rgb(0.2, 0.2, 4.0), Rgb(0, 0, 1e-3)};
    return triangle_mesh(tris, m);
}

TEST(LightSampler, PmfIsPowerOrUniform) {
    PatchMesh m = mixed_emitters();
    for (bool power : {true, false}) {
        LightSampler ls(m, power);
        ASSERT_EQ(ls.count(), 5u);
        double total = 0, wsum = 0;
        for (size_t i = 0; i < m.size(); ++i)
            if (!m.exitance[i].is_zero()) wsum += power ? m.area[i] * m.exitance[i].sum() : 1.0;
        for (size_t i = 0; i < m.size(); ++i) {
            double want = m.exitance[i].is_zero()
                              ? 0.0
                              : (power ? m.area[i] * m.exitance[i].sum() : 1.0) / wsum;
            EXPECT_NEAR(ls.pmf(int(i)), want, 1e-14)
                << "patch " << i << (power ? " power" : " uniform");
            total += ls.pmf(int(i));
        }
        EXPECT_NEAR(total, 1.0, 1e-14);
        EXPECT_EQ(ls.pmf(-1), 0.0);
        EXPECT_EQ(ls.pmf(int(m.size())), 0.0);
        // The ends of [0, 1) reach the first and the last emitter, never a dark patch.
        EXPECT_EQ(ls.sample(0.0).patch, 0);
        EXPECT_EQ(ls.sample(std::nextafter(1.0, 0.0)).patch, 6);
        for (int i = 0; i <= 1000; ++i) {
            auto c = ls.sample(i / 1000.0 * std::nextafter(1.0, 0.0));
            ASSERT_FALSE(m.exitance[size_t(c.patch)].is_zero());
            ASSERT_EQ(c.pmf, ls.pmf(c.patch));
        }
    }
    PatchMesh dark = triangle_mesh({{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}}}, {Rgb(0.0)});
    LightSampler none(dark);
    EXPECT_TRUE(none.empty());
    EXPECT_EQ(none.sample(0.5).patch, -1);
    EXPECT_EQ(none.sample_point(0.5, 0.5, 0.5).patch, -1);
}

TEST(LightSampler, ChiSquareOfSelectionCounts) {
    PatchMesh m = mixed_emitters();
    const size_t n = 1000000;
    for (bool power : {true, false}) {
        LightSampler ls(m, power);
        std::vector<double> obs(m.size(), 0.0), expd(m.size(), 0.0);
        Rng rng(power ? 21 : 22);
        for (size_t s = 0; s < n; ++s) obs[size_t(ls.sample(rng.uniform()).patch)] += 1;
        for (size_t i = 0; i < m.size(); ++i) expd[i] = double(n) * ls.pmf(int(i));
        expect_fit(power ? "light selection (power)" : "light selection (uniform)", obs, expd);
    }
}

// Owen scrambling keeps the (0,2)-sequence's nets: for every seed, the
// first 2^m points put exactly one point in each elementary interval of
// area 2^-m (every shape 2^-a x 2^-(m-a)), and so do points 2^m to 2^(m+1)
// (the next net of the sequence, which VisibilityReplicates::extend adds).
TEST(OwenScramble, KeepsTheNetsOfThe02Sequence) {
    for (uint64_t key = 1; key <= 6; ++key) {
        const Scramble2 s = scrambles(key);
        for (int m = 0; m <= 10; ++m)
            for (uint32_t first : {0u, 1u << m}) {
                const uint32_t n = 1u << m;
                for (int a = 0; a <= m; ++a) {
                    std::vector<int> count(n, 0);
                    for (uint32_t k = first; k < first + n; ++k) {
                        double u1, u2;
                        sample_02_owen(k, s, u1, u2);
                        ASSERT_TRUE(u1 >= 0 && u1 < 1 && u2 >= 0 && u2 < 1);
                        const uint32_t i = uint32_t(u1 * double(1u << a)),
                                       j = uint32_t(u2 * double(1u << (m - a)));
                        ++count[(i << (m - a)) | j];
                    }
                    for (uint32_t c = 0; c < n; ++c)
                        ASSERT_EQ(count[c], 1) << "key " << key << ", 2^" << m << " points from "
                                               << first << ", boxes 2^-" << a << " x 2^-" << m - a;
                }
            }
    }
}

// Over its seeds, each scrambled point is uniform in the square (nested
// uniform scrambling, Owen 1995): the 5th point of 200k scrambles on a
// 16 x 16 grid. Neither this nor the nets above tell Owen scrambling from a
// digital shift, which keeps the nets too (and passed the replicates'
// calibration in test_visibility.cpp at a mean square of 1.27): the choice
// rests on the variance rate Owen 1997 proves, not on a test here.
TEST(OwenScramble, ChiSquareOfAPointOverItsScrambles) {
    const int g = 16;
    const size_t n = 200000;
    std::vector<double> obs(size_t(g * g), 0.0), expd(size_t(g * g), double(n) / (g * g));
    for (size_t key = 0; key < n; ++key) {
        double u1, u2;
        sample_02_owen(5, scrambles(key), u1, u2);
        obs[size_t(int(u2 * g) * g + int(u1 * g))] += 1;
    }
    expect_fit("Owen-scrambled point over seeds", obs, expd);
}

TEST(LightSampler, ChiSquareOfPointsOnASquare) {
    // A unit square cut into three triangles of areas 0.5, 0.35 and 0.15 with one
    // exitance: power selection times uniform triangle sampling must be uniform
    // over the square. A 12 × 12 grid of cells.
    std::vector<std::array<Vec3, 3>> tris = {{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0.3, 1, 0}},
                                             {Vec3{1, 0, 0}, Vec3{1, 1, 0}, Vec3{0.3, 1, 0}},
                                             {Vec3{0, 0, 0}, Vec3{0.3, 1, 0}, Vec3{0, 1, 0}}};
    PatchMesh m = triangle_mesh(tris, {Rgb(2.0), Rgb(2.0), Rgb(2.0)});
    LightSampler ls(m, true);
    const int g = 12;
    const size_t n = 1000000;
    std::vector<double> obs(size_t(g * g), 0.0), expd(size_t(g * g), double(n) / (g * g));
    Rng rng(31);
    for (size_t s = 0; s < n; ++s) {
        double us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        LightSample l = ls.sample_point(us, u1, u2);
        ASSERT_GE(l.patch, 0);
        ASSERT_NEAR(l.pdf_area, 1.0, 1e-12);  // pmf A/ΣA over area A: uniform on the unit square
        ASSERT_NEAR(l.n.z, 1.0, 1e-15);
        ASSERT_NEAR(l.radiance.r, 2.0 * kInvPi, 1e-15);
        int ix = std::clamp(int(l.p.x * g), 0, g - 1), iy = std::clamp(int(l.p.y * g), 0, g - 1);
        obs[size_t(iy * g + ix)] += 1;
    }
    expect_fit("light points on a square", obs, expd);
}

}  // namespace
}  // namespace radsim
