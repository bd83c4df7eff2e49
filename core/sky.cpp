#include "core/sky.h"

#include <cmath>

namespace radsim {

Sky::Sky(const SkySettings& s) : s_(s) {
    zenith_ = 9 * s.diffuse_horizontal_lux / (7 * kPi);
    ground_ = s.ground_reflectance * s.diffuse_horizontal_lux / kPi;
}

Rgb Sky::radiance(const Vec3& dir) const {
    const double len = length(dir);
    if (!(len > 0)) return Rgb(0.0);
    const double cos_theta = dir.z / len;
    const double cd = cos_theta > 0 ? zenith_ * (1 + 2 * cos_theta) / 3 : ground_;
    return Rgb(cd / kLuminousEfficacy);
}

}  // namespace radsim
