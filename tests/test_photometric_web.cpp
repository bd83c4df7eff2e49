// PhotometricWeb: symmetry, interpolation, poles and flux against exact answers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/error.h"
#include "core/photometric_web.h"
#include "core/photometry.h"

using namespace radsim;

namespace {

std::vector<double> steps(double a, double b, double step) {
    std::vector<double> v;
    for (double x = a; x <= b + 1e-9; x += step) v.push_back(x);
    return v;
}

// A web of type `t` with the given angles and candela f(h, v).
PhotometricWeb web_of(PhotometricType t, std::vector<double> h, std::vector<double> v,
                      const std::function<double(double, double)>& f) {
    PhotometricWeb w;
    w.type = t;
    w.horizontal = std::move(h);
    w.vertical = std::move(v);
    for (double hh : w.horizontal)
        for (double vv : w.vertical) w.candela.push_back(f(hh, vv));
    w.source = "test.ies";
    w.finish();
    return w;
}

Vec3 random_direction(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(0, 1);
    const double z = 1 - 2 * u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(1 - z * z);
    return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

// Constant intensity over the sphere: flux 4 pi I exactly, the same value everywhere.
TEST(PhotometricWeb, AnIsotropicSourceHasFourPiTimesItsIntensity) {
    const PhotometricWeb w =
        web_of(PhotometricType::C, {0}, steps(0, 180, 7.5), [](double, double) { return 250; });
    EXPECT_NEAR(w.flux(), 4 * kPi * 250, 1e-9 * 4 * kPi * 250);
    std::mt19937 rng(1);
    for (int i = 0; i < 100; ++i) EXPECT_DOUBLE_EQ(w.intensity(random_direction(rng)), 250);
}

// A Lambertian downlight, I = I0 cos g below the horizon: flux pi I0 times
// the linear interpolant's deficit, 1 - h^2/12 at a step of h radians (the
// trapezoid rule's error term, -h^2/12 of f''/f = -1), to O(h^4) = 1e-10.
TEST(PhotometricWeb, ALambertianDownlightHasPiTimesItsPeak) {
    const PhotometricWeb w = web_of(PhotometricType::C, {0}, steps(0, 90, 1), [](double, double g) {
        return 1000 * std::cos(g * kPi / 180);
    });
    const double h = kPi / 180;
    EXPECT_NEAR(w.flux(), kPi * 1000 * (1 - h * h / 12), 1e-8 * kPi * 1000);
    EXPECT_NEAR(w.intensity({0, 0, -1}), 1000, 1e-9);
    EXPECT_EQ(w.intensity({0, 0, 1}), 0);  // above the horizon: outside the web
    EXPECT_NEAR(w.intensity({std::sin(0.5), 0, -std::cos(0.5)}), 1000 * std::cos(0.5), 0.2);
}

// Each symmetry of type C is the full web it stands for: intensity in every
// direction and flux equal to those of the mirrored web written out in full.
TEST(PhotometricWeb, EachSymmetryEqualsItsFullWeb) {
    // An asymmetric-looking distribution that has the symmetry by construction.
    auto quadrant = [](double c, double g) {
        const double a = std::fabs(std::cos(c * kPi / 180)), b = std::fabs(std::sin(c * kPi / 180));
        return 100 + 80 * a * a * a + 30 * b + 50 * std::sin(g * kPi / 180) * a;
    };
    auto bilateral = [](double c, double g) {  // symmetric about C0-C180: f(C) = f(-C)
        return 100 + 60 * std::cos(c * kPi / 180) + 20 * std::cos(2 * c * kPi / 180) + g;
    };
    auto lateral = [](double c, double g) {  // symmetric about C90-C270: f(C) = f(180 - C)
        return 100 + 60 * std::sin(c * kPi / 180) + 25 * std::cos(2 * c * kPi / 180) + 0.5 * g;
    };
    struct Case {
        std::vector<double> h;
        std::function<double(double, double)> f;
    };
    const std::vector<Case> cases = {{steps(0, 90, 15), quadrant},
                                     {steps(0, 180, 15), bilateral},
                                     {steps(90, 270, 15), lateral}};
    std::mt19937 rng(2);
    for (const Case& c : cases) {
        const PhotometricWeb sym = web_of(PhotometricType::C, c.h, steps(0, 180, 10), c.f);
        const PhotometricWeb full =
            web_of(PhotometricType::C, steps(0, 360, 15), steps(0, 180, 10), c.f);
        EXPECT_NEAR(sym.flux(), full.flux(), 1e-9 * full.flux())
            << c.h.front() << "-" << c.h.back();
        for (int i = 0; i < 400; ++i) {
            const Vec3 d = random_direction(rng);
            ASSERT_NEAR(sym.intensity(d), full.intensity(d), 1e-9 * full.intensity(d))
                << c.h.front() << "-" << c.h.back() << " at " << d.x << " " << d.y << " " << d.z;
        }
    }
}

// A full web may stop short of 360 (LM-63-1995): between its last plane and
// 360 it runs linearly back to C0, continuous across C0.
TEST(PhotometricWeb, AnOpenFullWebClosesContinuouslyAcrossC0) {
    const PhotometricWeb w = web_of(PhotometricType::C, steps(0, 340, 20), steps(0, 180, 30),
                                    [](double c, double) { return c == 0 ? 100 : 200 + c; });
    EXPECT_NEAR(w.intensity_at(350, 60), 0.5 * (540 + 100), 1e-9);
    EXPECT_NEAR(w.intensity_at(359.9999, 60), w.intensity_at(0.0001, 60), 0.01);
    EXPECT_NEAR(w.intensity_at(-10, 60), w.intensity_at(350, 60), 1e-9);
}

// Every plane passes through the poles: finish() gives them one value (the
// mean around the ring), so the intensity is continuous there.
TEST(PhotometricWeb, ThePolesHaveOneValue) {
    const PhotometricWeb w = web_of(PhotometricType::C, steps(0, 360, 90), steps(0, 180, 45),
                                    [](double c, double g) { return g == 0 ? 100 + c : 50; });
    // Planes 0, 90, 180, 270, 360 at nadir: 100, 190, 280, 370, 460; trapezoid
    // weights 90, 180, 180, 180, 90 over 720.
    const double mean = (90 * 100 + 180 * (190 + 280 + 370) + 90 * 460) / 720.0;
    for (double c : {0.0, 45.0, 133.0, 270.0}) EXPECT_NEAR(w.intensity_at(c, 0), mean, 1e-9) << c;
    const Vec3 a{1e-7, 0, -1}, b{-1e-7, 1e-7, -1};
    EXPECT_NEAR(w.intensity(a), w.intensity(b), 1e-3);
}

// Types B and A: the directions of photometric_web.h, and their solid angle
// (cos V dV dH): a constant web over H and V in [-90, 90] is a hemisphere.
TEST(PhotometricWeb, TypesAAndBPointAndIntegrateAsTheStandardSays) {
    auto f = [](double h, double v) { return 400 + h + 2 * v; };
    const PhotometricWeb b = web_of(PhotometricType::B, steps(-90, 90, 10), steps(-90, 90, 10), f);
    const PhotometricWeb a = web_of(PhotometricType::A, steps(-90, 90, 10), steps(-90, 90, 10), f);
    const double s = std::sin(0.3), c = std::cos(0.3);
    // Type B: nadir is (0, 0); V turns towards +y, H towards +x.
    EXPECT_NEAR(b.intensity({0, 0, -1}), 400, 1e-9);
    EXPECT_NEAR(b.intensity({0, s, -c}), f(0, 0.3 * 180 / kPi), 1e-9);
    EXPECT_NEAR(b.intensity({s, 0, -c}), f(0.3 * 180 / kPi, 0), 1e-9);
    EXPECT_EQ(b.intensity({0, 0, 1}), 0);  // behind: H beyond 90
    // Type A: (0, 0) along +x; V is the elevation, H clockwise from above.
    EXPECT_NEAR(a.intensity({1, 0, 0}), 400, 1e-9);
    EXPECT_NEAR(a.intensity({c, 0, s}), f(0, 0.3 * 180 / kPi), 1e-9);
    EXPECT_NEAR(a.intensity({c, -s, 0}), f(0.3 * 180 / kPi, 0), 1e-9);
    EXPECT_EQ(a.intensity({-1, 0, 0}), 0);
    const PhotometricWeb flat = web_of(PhotometricType::B, steps(-90, 90, 10), steps(-90, 90, 10),
                                       [](double, double) { return 40; });
    EXPECT_NEAR(flat.flux(), 2 * kPi * 40, 1e-9 * 2 * kPi * 40);
    // A web from 0 is mirrored: the same as the full one.
    const PhotometricWeb half = web_of(PhotometricType::B, steps(0, 90, 10), steps(0, 90, 10),
                                       [](double h, double v) { return 100 + h * v; });
    const PhotometricWeb whole = web_of(PhotometricType::B, steps(-90, 90, 10), steps(-90, 90, 10),
                                        [](double h, double v) { return 100 + std::fabs(h * v); });
    EXPECT_NEAR(half.flux(), whole.flux(), 1e-9 * whole.flux());
    std::mt19937 rng(3);
    for (int i = 0; i < 200; ++i) {
        const Vec3 d = random_direction(rng);
        ASSERT_NEAR(half.intensity(d), whole.intensity(d), 1e-9 * (1 + whole.intensity(d)));
    }
}

// The flux is the integral of what intensity() returns: checked by Monte
// Carlo over the sphere on an irregular asymmetric web.
TEST(PhotometricWeb, FluxIsTheIntegralOfTheIntensity) {
    const PhotometricWeb w =
        web_of(PhotometricType::C, {0, 10, 35, 90, 100, 180, 270, 300}, {0, 5, 30, 60, 85, 90, 120},
               [](double c, double g) {
                   return 50 + c * 0.7 + 300 * std::exp(-g / 30) + (g > 80 ? 40 : 0);
               });
    std::mt19937 rng(4);
    const int n = 2000000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
        const double x = w.intensity(random_direction(rng)) * 4 * kPi;
        sum += x;
        sum2 += x * x;
    }
    const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
    EXPECT_NEAR(w.flux(), mean, 4 * se) << "standard error " << se;
    EXPECT_LT(se, 1e-3 * mean);
}

TEST(PhotometricWeb, FinishRefusesWebsThatAreNotWebs) {
    auto bad = [](std::vector<double> h, std::vector<double> v, std::vector<double> cd,
                  PhotometricType t = PhotometricType::C) {
        PhotometricWeb w;
        w.type = t;
        w.horizontal = std::move(h);
        w.vertical = std::move(v);
        w.candela = std::move(cd);
        w.source = "lamp.ies";
        try {
            w.finish();
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(bad({0, 45}, {0, 90}, {1, 1, 1, 1}).find("lamp.ies: horizontal angles from 0 to 45"),
              std::string::npos);
    EXPECT_NE(bad({0}, {90, 0}, {1, 1}).find("ascending"), std::string::npos);
    EXPECT_NE(bad({0}, {0, 90}, {1, -1}).find("negative"), std::string::npos);
    EXPECT_NE(bad({0}, {0, 90}, {1}).find("1 candela values, not 2"), std::string::npos);
    EXPECT_NE(bad({0}, {0, 200}, {1, 1}).find("within 0 to 180"), std::string::npos);
    EXPECT_NE(bad({0, 90}, {-45, 90}, {1, 1, 1, 1}, PhotometricType::B).find("types A and B"),
              std::string::npos);
    EXPECT_NE(bad({0}, {0, NAN}, {1, 1}).find("finite"), std::string::npos);
    EXPECT_EQ(bad({0}, {0, 90}, {1, 1}), "");
}
