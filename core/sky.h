// The sky as a light source (issue 18, daylight; interface.md "Daylight").
// Built so far: the CIE standard overcast sky (Moon & Spencer 1942, adopted
// by the CIE in 1955; ISO 15469 / CIE S 011 keeps it as a separate formula),
// whose luminance at zenith angle theta is
//     L(theta) = L_z (1 + 2 cos theta) / 3,
// and whose unobstructed horizontal illuminance is
//     E_h = integral L cos dw = (7 pi / 9) L_z,
// so that L_z = 9 E_h / (7 pi) for a given diffuse horizontal illuminance.
// Below the horizon lies a uniform Lambertian ground of reflectance rho_g lit
// by the unobstructed sky: L_ground = rho_g E_h / pi.
// The daylight factor is the illuminance at a point as a percentage of E_h
// (CIE 171:2006, 5.9). Scenes are z-up (interface.md: +z is the zenith).
// Light is white: a luminance of L cd/m^2 is L / 179 W/(m^2 sr) per channel.
#pragma once
#include <string>

#include "core/photometry.h"
#include "core/vec.h"

namespace radsim {

struct SkySettings {
    std::string type = "cie-overcast";
    double diffuse_horizontal_lux = 10000;  // E_h of the unobstructed sky
    double ground_reflectance = 0.2;
};

class Sky {
  public:
    explicit Sky(const SkySettings& s);
    const SkySettings& settings() const { return s_; }
    // Radiance seen along direction `dir` (from the scene towards the sky;
    // need not be unit length), W/(m^2 sr) per channel: the sky above the
    // horizon, the ground below it.
    Rgb radiance(const Vec3& dir) const;
    // Zenith luminance, cd/m^2.
    double zenith_cd_m2() const { return zenith_; }
    // The unobstructed sky's horizontal illuminance, lux (E_h).
    double horizontal_lux() const { return s_.diffuse_horizontal_lux; }

  private:
    SkySettings s_;
    double zenith_ = 0;  // L_z, cd/m^2
    double ground_ = 0;  // L_ground, cd/m^2
};

}  // namespace radsim
