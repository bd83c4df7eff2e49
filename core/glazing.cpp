#include "core/glazing.h"

#include <algorithm>
#include <cmath>

namespace radsim {

namespace {

// Fresnel reflectances (s, p) of one air-glass face at incidence cos_i.
void fresnel(double cos_i, double& rs, double& rp, double& cos_t) {
    const double n = kGlassIndex;
    const double sin_t = std::sqrt(std::max(0.0, 1 - cos_i * cos_i)) / n;
    cos_t = std::sqrt(std::max(0.0, 1 - sin_t * sin_t));
    const double s = (cos_i - n * cos_t) / (cos_i + n * cos_t);
    const double p = (cos_t - n * cos_i) / (cos_t + n * cos_i);
    rs = s * s;
    rp = p * p;
}

double slab(double r, double a) { return (1 - r) * (1 - r) * a / (1 - r * r * a * a); }

}  // namespace

GlassSlab clear_glass_slab(double tau_n) {
    const double r0 =
        (kGlassIndex - 1) * (kGlassIndex - 1) / ((kGlassIndex + 1) * (kGlassIndex + 1));
    const double lossless = (1 - r0) / (1 + r0);
    // a_0 from tau_n = (1 - R0)² a / (1 - R0² a²): the positive root of
    // tau_n R0² a² + (1 - R0)² a - tau_n = 0.
    GlassSlab g;
    if (tau_n < lossless) {
        const double q = (1 - r0) * (1 - r0), k = tau_n * r0 * r0;
        g.a0 = (-q + std::sqrt(q * q + 4 * k * tau_n)) / (2 * k);
    } else {
        g.scale = tau_n / lossless;
    }
    return g;
}

double clear_glass_transmittance(double tau_n, double cos_theta) {
    if (!(tau_n > 0)) return 0;
    const double c = std::clamp(std::fabs(cos_theta), 0.0, 1.0);
    if (c == 0) return 0;
    const GlassSlab g = clear_glass_slab(tau_n);
    double rs, rp, cos_t;
    fresnel(c, rs, rp, cos_t);
    const double a = std::pow(g.a0, 1 / cos_t);
    return g.scale * 0.5 * (slab(rs, a) + slab(rp, a));
}

Rgb clear_glass_transmittance(const Rgb& tau_n, double cos_theta) {
    return Rgb(clear_glass_transmittance(tau_n.r, cos_theta),
               clear_glass_transmittance(tau_n.g, cos_theta),
               clear_glass_transmittance(tau_n.b, cos_theta));
}

double clear_glass_hemispherical(double tau_n) {
    // Gauss-Legendre would do; 2,000 midpoints in cos² are ample for a smooth curve.
    constexpr int kSteps = 2000;
    double s = 0;
    for (int k = 0; k < kSteps; ++k) {
        const double u = (k + 0.5) / kSteps;  // u = cos² θ: 2 cos θ sin θ dθ = du
        s += clear_glass_transmittance(tau_n, std::sqrt(u));
    }
    return s / kSteps;
}

}  // namespace radsim
