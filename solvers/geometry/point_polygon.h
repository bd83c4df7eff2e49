// Closed-form form factor from a differential area to a polygon: Lambert's
// contour integral (Cohen & Wallace 1993, Eq. 4.21; Howell's catalogue, B-2),
//   F_{dA->P} = 1/(2 pi) sum_k  gamma_k  n · (R_k x R_{k+1}) / |R_k x R_{k+1}|,
// with R_k the vectors from the point to the polygon's vertices and gamma_k the
// angle they subtend. The polygon is first clipped to the point's hemisphere,
// so the formula stays exact for polygons that straddle the tangent plane,
// and it has no 1/r² singularity: it stays finite for a point on a touching edge.
#pragma once
#include <cmath>

#include "core/photometry.h"
#include "core/vec.h"

namespace radsim {

// Polygon of at most kMaxClip vertices (a triangle clipped by one plane has at most 4).
constexpr int kMaxClip = 8;

// Factor from point p with unit normal n to the polygon v[0..count), whose
// front (emitting side) is given by its winding. Returns 0 when the point
// is behind the polygon or the polygon is below the point's horizon.
inline double point_to_polygon_factor(const Vec3& p, const Vec3& n, const Vec3* v, int count) {
    // The polygon is seen from its front only when p is on the front side.
    Vec3 pn = cross(v[1] - v[0], v[2] - v[0]);
    if (dot(p - v[0], pn) <= 0) return 0;
    // Clip against the half-space n·(x - p) >= 0 (Sutherland–Hodgman).
    Vec3 c[kMaxClip];
    int m = 0;
    for (int i = 0; i < count && m < kMaxClip - 1; ++i) {
        const Vec3& a = v[i];
        const Vec3& b = v[(i + 1) % count];
        double da = dot(a - p, n), db = dot(b - p, n);
        if (da >= 0) c[m++] = a;
        if ((da >= 0) != (db >= 0)) c[m++] = a + (b - a) * (da / (da - db));
    }
    if (m < 3) return 0;
    double sum = 0;
    for (int i = 0; i < m; ++i) {
        Vec3 r0 = c[i] - p, r1 = c[(i + 1) % m] - p;
        Vec3 x = cross(r0, r1);
        double xl = length(x);
        if (xl <= 0) continue;
        double gamma = std::atan2(xl, dot(r0, r1));
        sum += gamma * dot(n, x) / xl;
    }
    // The sign of the sum follows the winding; the front test above fixed which side sees it.
    return std::fabs(sum) / (2 * kPi);
}

}  // namespace radsim
