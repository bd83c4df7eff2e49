// A luminaire placed in the scene: a photometric web (from an IES or
// EULUMDAT file, or made for a point or a spot light) at a position and in a
// frame, scaled by its dimming and the scene's maintenance factor. It is a
// point source: its light leaves from `position` with the web's intensity
// (interface.md, "Additions: Luminaires").
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/photometric_web.h"

namespace radsim {

struct Luminaire {
    std::string name;
    std::string origin;  // for messages: "scene.json: luminaires[2]"
    std::shared_ptr<const PhotometricWeb> web;
    Vec3 position;  // metres
    // The luminaire frame in the scene (orthonormal, right-handed): x the C0
    // direction, y C90, z up; the photometric nadir (`aim`) is -z.
    Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
    double scale = 1;  // dimming x maintenance factor, on the web's candela

    // Luminous intensity (cd) towards the unit scene direction d.
    double candela(const Vec3& d) const {
        return scale * web->intensity({dot(d, x), dot(d, y), dot(d, z)});
    }
    double lumens() const { return scale * web->flux(); }
};

// The frame of a luminaire aimed along `aim` whose C0 plane is `c0` projected
// off the aim or, when `c0` is zero, the scene's +x (+y when the aim is
// along x) turned by `rotate_deg` about the aim's axis. False when the aim
// is zero or c0 lies along it.
bool luminaire_frame(const Vec3& aim, const Vec3& c0, double rotate_deg, Luminaire& l);

// A hash of everything about the luminaires that changes the light (for a
// run's fingerprint): positions, frames, scales and the webs' numbers.
uint64_t luminaires_fingerprint(const std::vector<Luminaire>& luminaires);

// Isotropic: `cd` in every direction (a point light of 4 pi cd lumens).
PhotometricWeb isotropic_web(double cd);
// A spot light: `cd` out to half the cone angle from the nadir, falling
// linearly to 0 over `falloff_deg` beyond it (a step when 0).
PhotometricWeb spot_web(double cd, double cone_deg, double falloff_deg);

}  // namespace radsim
