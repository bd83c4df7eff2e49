// The sky as a light source (issue 18, daylight; interface.md "Daylight").
//
// The CIE standard overcast sky (Moon & Spencer 1942, adopted by the CIE in
// 1955; ISO 15469 / CIE S 011 keeps it as a separate formula), whose
// luminance at zenith angle Z is
//     L(Z) = L_z (1 + 2 cos Z) / 3,
// and whose unobstructed horizontal illuminance is E_h = (7 pi / 9) L_z.
//
// The CIE standard general sky (ISO 15469:2004 / CIE S 011/E:2003): 15
// types, from overcast to cloudless, each a gradation function of the zenith
// angle Z and an indicatrix function of the angle chi from the sun,
//     phi(Z) = 1 + a exp(b / cos Z),  phi(pi/2) = 1,
//     f(chi) = 1 + c (exp(d chi) - exp(d pi / 2)) + e cos^2 chi,
//     L / L_z = f(chi) phi(Z) / (f(Z_s) phi(0)),
// with (a, b) one of six gradation groups and (c, d, e) one of six
// indicatrix groups (Darula & Kittler 2002); type 12 is the CIE standard
// clear sky. L_z follows from the given diffuse horizontal illuminance by
// integrating the distribution over the hemisphere.
//
// Below the horizon lies a uniform Lambertian ground of reflectance rho_g
// lit by the unobstructed sky and sun: L_ground = rho_g (E_h + E_dn sin a_s) / pi. The daylight
// factor is the illuminance at a point as a percentage of E_h (CIE 171:2006, 5.9). Scenes are z-up:
// +z is the zenith. Light is white: a luminance of L cd/m^2 is L / 179 W/(m^2 sr) per channel.
#pragma once
#include <string>

#include "core/photometry.h"
#include "core/solar_position.h"
#include "core/vec.h"

namespace radsim {

struct SkySettings {
    std::string type = "cie-overcast";      // or "cie-clear", "cie-15:N"
    int general_type = 0;                   // 1..15 for the general sky; 0 the overcast formula
    double diffuse_horizontal_lux = 10000;  // E_h of the unobstructed sky
    double ground_reflectance = 0.2;
    // Where the sun stands (general types whose indicatrix depends on it),
    // from the site, date and time.
    bool has_sun = false;
    SunPosition sun;
    Site site;
    // The sun's beam: illuminance on a plane facing the sun, lux (0: none).
    // A parallel beam from the sun's centre (its 0.53 degree disc is not
    // resolved: shadows are sharp).
    double direct_normal_lux = 0;
    // Whether the brightness (diffuse_horizontal_lux, and the clear sky's
    // beam unless given) was modelled from the sun's altitude
    // (model_sky_brightness) rather than given; the clear sky's turbidity.
    bool brightness_modelled = false;
    double turbidity = 2.45;
};

// The (a, b, c, d, e) of general sky type 1..15.
struct GeneralSkyParameters {
    double a, b, c, d, e;
};
GeneralSkyParameters general_sky_parameters(int type);
// Types whose indicatrix is 1 everywhere (1, 3, 5): they need no sun.
bool general_sky_needs_sun(int type);

// A sky's brightness from the date and time alone (interface.md, "Daylight":
// "the date and time (with a sky model's default turbidity)"): the zenith
// luminance from the sun's altitude a_s, as Radiance's gensky models it,
// - the overcast sky, L_z = 8.6 sin a_s + 0.123 kcd/m² (Krochmann's
//   E_h = 0.30 + 21.0 sin a_s klx, IES RP-21's overcast availability);
// - the clear sky (type 12), L_z = (1.376 T - 1.81) tan a_s + 0.38 kcd/m²
//   at turbidity T (Karayel, Navvab, Ne'eman & Selkowitz 1984, "Zenith
//   luminance and sky luminance distributions for daylighting
//   calculations"), a_s capped at 87 degrees as gensky caps it;
// and E_h = L_z times the distribution's integral. The clear sky's sun, unless
// `beam_given`, gets gensky's beam: a disc of 6e-5 sr of luminance
// 1.5e9 (1.147 - 0.147 / max(sin a_s, 0.16)) cd/m². Needs `s.has_sun`; sets
// diffuse_horizontal_lux (and direct_normal_lux) and brightness_modelled.
// Returns false, changing nothing, for the types it has no model of.
bool model_sky_brightness(SkySettings& s, bool beam_given);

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
    // The ground's luminance, cd/m^2; a general sky's (a, b, c, d, e) and
    // its normalisation f(Z_s) phi(0) (for writers of the same sky
    // elsewhere: core/radiance_export.h).
    double ground_cd_m2() const { return ground_; }
    const GeneralSkyParameters& parameters() const { return p_; }
    double normalisation() const { return norm_; }
    // The unobstructed sky's horizontal illuminance, lux (E_h).
    double horizontal_lux() const { return s_.diffuse_horizontal_lux; }
    // The unit vector towards the sun in scene coordinates (where it was placed).
    const Vec3& sun_direction() const { return sun_; }
    // The sun's beam: whether there is one, and its irradiance on an
    // unobstructed surface of unit normal n, E_dn max(0, n . s), W/m² per channel.
    bool has_beam() const { return s_.has_sun && s_.direct_normal_lux > 0; }
    Rgb beam_irradiance(const Vec3& n) const {
        const double c = dot(n, sun_);
        return Rgb(has_beam() && c > 0 ? s_.direct_normal_lux * c / kLuminousEfficacy : 0.0);
    }

  private:
    // L / L_z above the horizon, unit `d` with d.z > 0.
    double relative(const Vec3& d) const;
    SkySettings s_;
    GeneralSkyParameters p_{};
    Vec3 sun_{0, 0, 1};
    double norm_ = 1;    // f(Z_s) phi(0)
    double zenith_ = 0;  // L_z, cd/m^2
    double ground_ = 0;  // L_ground, cd/m^2
};

}  // namespace radsim
