#include "core/luminaire.h"

#include <cmath>
#include <cstring>

#include "core/sampling.h"

namespace radsim {

bool luminaire_frame(const Vec3& aim, const Vec3& c0, double rotate_deg, Luminaire& l) {
    if (!(length(aim) > 0)) return false;
    l.z = -normalize(aim);
    Vec3 ref = c0;
    if (length(c0) == 0) ref = std::fabs(l.z.x) > 0.999 ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
    Vec3 x0 = ref - l.z * dot(ref, l.z);
    if (!(length(x0) > 1e-9 * length(ref))) return false;
    x0 = normalize(x0);
    const double r = rotate_deg * 3.14159265358979323846 / 180;
    l.x = x0 * std::cos(r) + cross(l.z, x0) * std::sin(r);
    l.y = cross(l.z, l.x);
    return true;
}

uint64_t luminaires_fingerprint(const std::vector<Luminaire>& luminaires) {
    uint64_t h = 0x6c756d696e616972ull;
    auto mix = [&h](double v) {
        uint64_t b;
        std::memcpy(&b, &v, 8);
        h = mix64(h ^ mix64(b + 0x9e3779b97f4a7c15ull));
    };
    for (const Luminaire& l : luminaires) {
        for (const Vec3& v : {l.position, l.x, l.y, l.z}) {
            mix(v.x);
            mix(v.y);
            mix(v.z);
        }
        mix(l.scale);
        mix(double(l.web->type));
        for (const auto* a : {&l.web->vertical, &l.web->horizontal, &l.web->candela}) {
            mix(double(a->size()));
            for (double v : *a) mix(v);
        }
    }
    return h;
}

PhotometricWeb isotropic_web(double cd) {
    PhotometricWeb w;
    w.vertical = {0, 180};
    w.horizontal = {0};
    w.candela = {cd, cd};
    w.source = "point";
    w.finish();
    return w;
}

PhotometricWeb spot_web(double cd, double cone_deg, double falloff_deg) {
    PhotometricWeb w;
    const double half = 0.5 * cone_deg;
    const double edge = std::min(180.0, half + std::max(falloff_deg, 1e-6));
    w.horizontal = {0};
    w.vertical = {0, half};
    w.candela = {cd, cd};
    if (edge > half) {
        w.vertical.push_back(edge);
        w.candela.push_back(0);
    }
    w.source = "spot";
    w.finish();
    return w;
}

}  // namespace radsim
