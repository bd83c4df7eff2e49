#include "core/ray_tracer.h"

#include <cmath>

namespace radsim {

void RayTracer::intersect_batch(const Ray* rays, size_t n, Hit* out, bool) const {
    for (size_t i = 0; i < n; ++i) out[i] = intersect(rays[i]);
}

void RayTracer::occluded_batch(const Ray* rays, size_t n, uint8_t* out, bool) const {
    for (size_t i = 0; i < n; ++i) out[i] = occluded(rays[i]);
}

bool intersect_triangle(const Ray& r, const Vec3& a, const Vec3& b, const Vec3& c, double& t,
                        double& u, double& v) {
    Vec3 e1 = b - a, e2 = c - a;
    Vec3 p = cross(r.dir, e2);
    double det = dot(e1, p);
    if (det == 0 || !std::isfinite(det)) return false;
    double inv = 1.0 / det;
    Vec3 s = r.org - a;
    u = dot(s, p) * inv;
    if (u < 0 || u > 1) return false;
    Vec3 q = cross(s, e1);
    v = dot(r.dir, q) * inv;
    if (v < 0 || u + v > 1) return false;
    t = dot(e2, q) * inv;
    return t > r.tnear && t < r.tfar;
}

}  // namespace radsim
