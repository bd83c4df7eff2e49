// PhotometricWeb: the file's symmetry, bilinear interpolation on the web,
// and the exact flux of that interpolant (photometric_web.h).
#include "core/photometric_web.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace radsim {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180;

std::string deg(double a) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", a);
    return buf;
}

bool ascending(const std::vector<double>& a) {
    for (size_t i = 0; i < a.size(); ++i)
        if (!std::isfinite(a[i]) || (i > 0 && !(a[i] > a[i - 1]))) return false;
    return true;
}

// Index k with a[k] <= x <= a[k + 1] and the weight of a[k + 1]; a has >= 2 entries.
std::pair<size_t, double> bracket(const std::vector<double>& a, double x) {
    size_t k = size_t(std::upper_bound(a.begin(), a.end(), x) - a.begin());
    k = std::clamp<size_t>(k, 1, a.size() - 1) - 1;
    return {k, std::clamp((x - a[k]) / (a[k + 1] - a[k]), 0.0, 1.0)};
}

// ∫ over [v0, v1] of the linear interpolant of (f0, f1) times sin v (radians):
// the weights of f0 and f1. With ∫ v sin v = sin v - v cos v.
std::pair<double, double> sin_weights(double v0, double v1) {
    const double d = v1 - v0, s = std::sin(v1) - std::sin(v0);
    return {(d * std::cos(v0) - s) / d, (s - d * std::cos(v1)) / d};
}

}  // namespace

void PhotometricWeb::finish() {
    auto fail = [&](const std::string& what) { throw InputError(source + ": " + what); };
    if (vertical.empty() || horizontal.empty()) fail("the web has no angles");
    if (!ascending(vertical)) fail("vertical angles are not finite and strictly ascending");
    if (!ascending(horizontal)) fail("horizontal angles are not finite and strictly ascending");
    if (candela.size() != vertical.size() * horizontal.size())
        fail("the web has " + std::to_string(candela.size()) + " candela values, not " +
             std::to_string(vertical.size() * horizontal.size()));
    for (double c : candela)
        if (!std::isfinite(c) || c < 0)
            fail("a candela value is negative or not finite");
        else if (c > 1e12)  // no luminaire; the flux's integral stays finite
            fail("a candela value is above 1e12 cd");
    const double v0 = vertical.front(), v1 = vertical.back();
    const double h0 = horizontal.front(), h1 = horizontal.back();
    if (type == PhotometricType::C) {
        if (v0 < 0 || v1 > 180)
            fail("vertical angles from " + deg(v0) + " to " + deg(v1) +
                 ": type C needs them within 0 to 180");
        const bool ok = (horizontal.size() == 1 && h0 == 0) ||
                        (h0 == 0 && (h1 == 90 || h1 == 180 || (h1 > 180 && h1 <= 360))) ||
                        (h0 == 90 && h1 == 270);
        if (!ok)
            fail("horizontal angles from " + deg(h0) + " to " + deg(h1) +
                 ": type C needs 0 alone, or 0 to 90, 180 or 360, or 90 to 270");
    } else {
        if (v0 < -90 || v1 > 90 || (v0 != -90 && v0 != 0))
            fail("vertical angles from " + deg(v0) + " to " + deg(v1) +
                 ": types A and B need -90 or 0 to at most 90");
        if (h0 < -90 || h1 > 90 || (h0 != -90 && h0 != 0))
            fail("horizontal angles from " + deg(h0) + " to " + deg(h1) +
                 ": types A and B need -90 or 0 to at most 90");
    }
    // Poles: every plane passes through them, so they get one value, the
    // mean of the planes' values around the ring (trapezoid weights).
    const size_t nv = vertical.size(), nh = horizontal.size();
    auto pole = [&](size_t iv) {
        if (nh == 1) return;
        double sum = 0, wsum = 0;
        for (size_t ih = 0; ih < nh; ++ih) {
            const double w = (ih > 0 ? horizontal[ih] - horizontal[ih - 1] : 0) +
                             (ih + 1 < nh ? horizontal[ih + 1] - horizontal[ih] : 0);
            sum += w * candela[ih * nv + iv];
            wsum += w;
        }
        for (size_t ih = 0; ih < nh; ++ih) candela[ih * nv + iv] = sum / wsum;
    };
    const double lo_pole = type == PhotometricType::C ? 0 : -90,
                 hi_pole = type == PhotometricType::C ? 180 : 90;
    if (v0 == lo_pole) pole(0);
    if (v1 == hi_pole) pole(nv - 1);
}

double PhotometricWeb::intensity_at(double h, double v) const {
    const size_t nv = vertical.size(), nh = horizontal.size();
    if (nv == 0 || nh == 0) return 0;
    const double h0 = horizontal.front(), h1 = horizontal.back();
    bool wrap = false;  // interpolate from the last plane across 360 back to C0
    if (type == PhotometricType::C) {
        h = std::fmod(h, 360.0);
        if (h < 0) h += 360;
        if (nh == 1)
            h = h0;
        else if (h1 == 90) {
            h = std::fmod(h, 180.0);
            if (h > 90) h = 180 - h;
        } else if (h1 == 180) {
            if (h > 180) h = 360 - h;
        } else if (h0 == 90) {  // symmetric about the C90-C270 plane
            if (h < 90)
                h = 180 - h;
            else if (h > 270)
                h = 540 - h;
        } else
            wrap = h > h1;
    } else {
        if (h0 == 0) h = std::fabs(h);
        if (vertical.front() == 0) v = std::fabs(v);
        if (h < h0 || h > h1) return 0;
    }
    if (v < vertical.front() || v > vertical.back()) return 0;
    // Along the vertical angles of plane ih.
    auto along = [&](size_t ih) {
        const double* row = &candela[ih * nv];
        if (nv == 1) return row[0];
        const auto [k, t] = bracket(vertical, v);
        return (1 - t) * row[k] + t * row[k + 1];
    };
    if (nh == 1) return along(0);
    if (wrap) {
        const double t = (h - h1) / (360 - h1);
        return (1 - t) * along(nh - 1) + t * along(0);
    }
    const auto [k, t] = bracket(horizontal, h);
    return (1 - t) * along(k) + t * along(k + 1);
}

double PhotometricWeb::intensity(const Vec3& d) const {
    double h, v;
    switch (type) {
        case PhotometricType::C:
            v = std::acos(std::clamp(-d.z, -1.0, 1.0)) / kDeg;
            h = std::atan2(d.y, d.x) / kDeg;
            break;
        case PhotometricType::B:
            v = std::asin(std::clamp(d.y, -1.0, 1.0)) / kDeg;
            h = std::atan2(d.x, -d.z) / kDeg;
            break;
        default:  // A
            v = std::asin(std::clamp(d.z, -1.0, 1.0)) / kDeg;
            h = std::atan2(-d.y, d.x) / kDeg;
            break;
    }
    return intensity_at(h, v);
}

double PhotometricWeb::flux() const {
    if (vertical.empty() || horizontal.empty()) return 0;
    // Break the sphere's (h, v) rectangle at every angle that the symmetry
    // maps a web angle to, so that on each cell the interpolant is bilinear
    // (one plane interval, one vertical interval, or the zero outside the
    // range), then integrate each cell exactly: the trapezoid rule in h
    // (linear), sin_weights in v against the solid angle's sin g (type C) or
    // cos V = sin(V + 90°) (A, B).
    const bool c = type == PhotometricType::C;
    std::vector<double> hs, vs;
    for (double x : horizontal)
        for (double y : {x, -x, 180 - x, 180 + x, 360 - x, x - 180, x + 360, 540 - x})
            hs.push_back(y);
    for (double x : vertical)
        for (double y : {x, -x}) vs.push_back(y);
    const double hlo = c ? 0 : -180, hhi = c ? 360 : 180, vlo = c ? 0 : -90, vhi = c ? 180 : 90;
    for (double y : {hlo, hhi, -90.0, 90.0}) hs.push_back(y);
    for (double y : {vlo, vhi}) vs.push_back(y);
    auto tidy = [](std::vector<double>& a, double lo, double hi) {
        a.erase(std::remove_if(a.begin(), a.end(), [&](double x) { return x < lo || x > hi; }),
                a.end());
        std::sort(a.begin(), a.end());
        a.erase(std::unique(a.begin(), a.end()), a.end());
    };
    tidy(hs, hlo, hhi);
    tidy(vs, vlo, vhi);
    // A cell's corner values are the interpolant's limits from inside the
    // cell: evaluated a hair inside (the web may jump to zero at its edge).
    const double eps = 1e-9;
    double total = 0;
    for (size_t i = 0; i + 1 < hs.size(); ++i)
        for (size_t j = 0; j + 1 < vs.size(); ++j) {
            const double ha = hs[i] + eps, hb = hs[i + 1] - eps;
            const double va = vs[j] + eps, vb = vs[j + 1] - eps;
            const double f00 = intensity_at(ha, va), f01 = intensity_at(ha, vb),
                         f10 = intensity_at(hb, va), f11 = intensity_at(hb, vb);
            const double shift = c ? 0 : 90;
            const auto [w0, w1] = sin_weights((vs[j] + shift) * kDeg, (vs[j + 1] + shift) * kDeg);
            total += 0.5 * (hs[i + 1] - hs[i]) * kDeg * ((f00 + f10) * w0 + (f01 + f11) * w1);
        }
    return total;
}

}  // namespace radsim
