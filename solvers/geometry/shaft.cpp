#include "solvers/geometry/shaft.h"

#include <algorithm>
#include <cmath>

namespace radsim {

namespace {

// Bound of box b on axis `axis`, side `hi` (false: the lower bound).
double bound(const Box3& b, int axis, bool hi) { return hi ? b.hi[axis] : b.lo[axis]; }

// Which box reaches furthest on (axis, side): 0 for a, 1 for b, -1 when they tie.
int extreme(const Box3& a, const Box3& b, int axis, bool hi) {
    double x = bound(a, axis, hi), y = bound(b, axis, hi);
    if (x == y) return -1;
    return (hi ? x > y : x < y) ? 0 : 1;
}

}  // namespace

Shaft::Shaft(const Box3& a, const Box3& b) {
    box_ = a;
    box_.extend(b);
    const Box3* boxes[2] = {&a, &b};
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            for (int si = 0; si < 2; ++si)
                for (int sj = 0; sj < 2; ++sj) {
                    int ei = extreme(a, b, i, si), ej = extreme(a, b, j, sj);
                    if (ei < 0 || ej < 0 || ei == ej)
                        continue;  // the union box's faces suffice here
                    // The plane holds the edge of box ei at (i: its si bound, j: its sj bound)
                    // and the parallel edge of box ej; its normal lies in the (i, j) plane.
                    const Box3& p = *boxes[ei];
                    const Box3& q = *boxes[ej];
                    double ai = bound(p, i, si), aj = bound(p, j, sj);
                    double bi = bound(q, i, si), bj = bound(q, j, sj);
                    Vec3 n;
                    n[i] = bj - aj;
                    n[j] = -(bi - ai);
                    // Outward: towards the union box's corner on (si, sj), which lies outside the
                    // hull.
                    double ci = bound(box_, i, si), cj = bound(box_, j, sj);
                    double side = n[i] * (ci - ai) + n[j] * (cj - aj);
                    if (side == 0) continue;
                    if (side < 0) n = -n;
                    double len = length(n);
                    if (!(len > 0)) continue;
                    n = n / len;
                    Vec3 on;
                    on[i] = ai;
                    on[j] = aj;
                    n_[count_] = n;
                    d_[count_] = dot(n, on);
                    ++count_;
                }
}

// The faces' tolerance never exceeds a quarter of the shaft's extent, so a
// thin shaft (a sensor level with a lamp's edge) keeps an inside.
static double face_tol(const Box3& box, int k, double tol) {
    return std::min(tol, 0.25 * (box.hi[k] - box.lo[k]));
}

bool Shaft::may_overlap(const Box3& b, double tol) const {
    for (int k = 0; k < 3; ++k) {
        double t = face_tol(box_, k, tol);
        if (b.hi[k] < box_.lo[k] + t || b.lo[k] > box_.hi[k] - t) return false;
    }
    for (int p = 0; p < count_; ++p) {
        // The box's corner furthest inside the plane.
        const Vec3& n = n_[p];
        Vec3 c(n.x > 0 ? b.lo.x : b.hi.x, n.y > 0 ? b.lo.y : b.hi.y, n.z > 0 ? b.lo.z : b.hi.z);
        if (dot(n, c) - d_[p] > -tol) return false;
    }
    return true;
}

bool Shaft::may_enter(const Vec3& p0, const Vec3& p1, const Vec3& p2, double tol) const {
    for (int k = 0; k < 3; ++k) {
        double t = face_tol(box_, k, tol);
        if (std::max({p0[k], p1[k], p2[k]}) < box_.lo[k] + t) return false;
        if (std::min({p0[k], p1[k], p2[k]}) > box_.hi[k] - t) return false;
    }
    for (int p = 0; p < count_; ++p) {
        const Vec3& n = n_[p];
        if (std::min({dot(n, p0), dot(n, p1), dot(n, p2)}) - d_[p] > -tol) return false;
    }
    return true;
}

}  // namespace radsim
