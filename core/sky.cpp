#include "core/sky.h"

#include <algorithm>
#include <cmath>

namespace radsim {

namespace {

// Gradation groups I-VI (a, b) and indicatrix groups 1-6 (c, d, e), and
// the groups of each of the 15 types (ISO 15469:2004, table 1).
constexpr double kGradation[6][2] = {{4.0, -0.70},  {1.1, -0.8},   {0.0, -1.0},
                                     {-1.0, -0.55}, {-1.0, -0.32}, {-1.0, -0.15}};
constexpr double kIndicatrix[6][3] = {{0, -1.0, 0},     {2, -1.5, 0.15},  {5, -2.5, 0.30},
                                      {10, -3.0, 0.45}, {16, -3.0, 0.30}, {24, -2.8, 0.15}};
constexpr int kTypeGroups[15][2] = {{0, 0}, {0, 1}, {1, 0}, {1, 1}, {2, 0}, {2, 1}, {2, 2}, {2, 3},
                                    {3, 1}, {3, 2}, {3, 3}, {4, 3}, {4, 4}, {5, 4}, {5, 5}};

double gradation(const GeneralSkyParameters& p, double cos_z) {
    return cos_z > 0 ? 1 + p.a * std::exp(p.b / cos_z) : 1.0;
}

double indicatrix(const GeneralSkyParameters& p, double chi) {
    const double c = std::cos(chi);
    return 1 + p.c * (std::exp(p.d * chi) - std::exp(p.d * kPi / 2)) + p.e * c * c;
}

}  // namespace

GeneralSkyParameters general_sky_parameters(int type) {
    const int* g = kTypeGroups[type - 1];
    return {kGradation[g[0]][0], kGradation[g[0]][1], kIndicatrix[g[1]][0], kIndicatrix[g[1]][1],
            kIndicatrix[g[1]][2]};
}

bool general_sky_needs_sun(int type) { return kTypeGroups[type - 1][1] != 0; }

bool model_sky_brightness(SkySettings& s, bool beam_given) {
    if (!s.has_sun || (s.general_type != 0 && s.general_type != 12)) return false;
    const double alt = s.sun.altitude_deg * kPi / 180;
    double zenith_cd;
    if (s.general_type == 0) {
        zenith_cd = 1000 * (8.6 * std::sin(alt) + 0.123);
    } else {
        const double capped = std::min(alt, 87 * kPi / 180);
        zenith_cd = std::max(0.0, 1000 * ((1.376 * s.turbidity - 1.81) * std::tan(capped) + 0.38));
        if (!beam_given)
            s.direct_normal_lux = 6e-5 * 1.5e9 * (1.147 - 0.147 / std::max(std::sin(alt), 0.16));
    }
    // E_h / L_z of the distribution: the Sky of a unit horizontal illuminance
    // has that zenith luminance's reciprocal.
    SkySettings unit = s;
    unit.diffuse_horizontal_lux = 1;
    s.diffuse_horizontal_lux = zenith_cd / Sky(unit).zenith_cd_m2();
    s.brightness_modelled = true;
    return true;
}

Sky::Sky(const SkySettings& s) : s_(s) {
    if (s.has_sun) {
        // Azimuth from north through east; north is the scene's +y turned
        // north_deg clockwise (seen from above).
        const double alt = s.sun.altitude_deg * kPi / 180;
        const double az = (s.sun.azimuth_deg + s.site.north_deg) * kPi / 180;
        sun_ = {std::cos(alt) * std::sin(az), std::cos(alt) * std::cos(az), std::sin(alt)};
    }
    if (s.general_type > 0) {
        p_ = general_sky_parameters(s.general_type);
        const double zs = std::acos(std::min(1.0, std::max(-1.0, sun_.z)));
        norm_ = indicatrix(p_, zs) * gradation(p_, 1.0);
        // E_h = L_z * integral of (L / L_z) cos Z dw: a midpoint rule over
        // 180 zenith and 720 azimuth cells (1e-5 here against a finer one).
        const int nz = 180, na = 720;
        double integral = 0;
        for (int i = 0; i < nz; ++i) {
            const double z = (i + 0.5) * (kPi / 2) / nz;
            for (int j = 0; j < na; ++j) {
                const double a = (j + 0.5) * 2 * kPi / na;
                const Vec3 d{std::sin(z) * std::cos(a), std::sin(z) * std::sin(a), std::cos(z)};
                integral += relative(d) * std::cos(z) * std::sin(z);
            }
        }
        integral *= (kPi / 2 / nz) * (2 * kPi / na);
        zenith_ = s.diffuse_horizontal_lux / integral;
    } else {
        zenith_ = 9 * s.diffuse_horizontal_lux / (7 * kPi);
    }
    const double beam_h = has_beam() ? s.direct_normal_lux * std::max(0.0, sun_.z) : 0.0;
    ground_ = s.ground_reflectance * (s.diffuse_horizontal_lux + beam_h) / kPi;
}

double Sky::relative(const Vec3& d) const {
    if (s_.general_type == 0) return (1 + 2 * d.z) / 3;
    const double chi = std::acos(std::min(1.0, std::max(-1.0, dot(d, sun_))));
    return indicatrix(p_, chi) * gradation(p_, d.z) / norm_;
}

Rgb Sky::radiance(const Vec3& dir) const {
    const double len = length(dir);
    if (!(len > 0)) return Rgb(0.0);
    const Vec3 d = dir / len;
    const double cd = d.z > 0 ? zenith_ * relative(d) : ground_;
    return Rgb(cd / kLuminousEfficacy);
}

}  // namespace radsim
