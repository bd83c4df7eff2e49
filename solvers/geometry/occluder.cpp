#include "solvers/geometry/occluder.h"

#include <algorithm>
#include <cmath>

#include "core/polygon2.h"

namespace radsim {

namespace {

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Convex hull of p (which it sorts) into h, counter-clockwise, collinear
// points dropped (Andrew's monotone chain). No allocation once h has grown.
void convex_hull(std::vector<Vec2>& p, std::vector<Vec2>& h) {
    std::sort(p.begin(), p.end(),
              [](const Vec2& a, const Vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    if (p.size() < 3) {
        h = p;
        return;
    }
    h.resize(2 * p.size());
    size_t k = 0;
    for (size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && cross2(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
        h[k++] = p[i - 1];
    }
    h.resize(k - 1);
}

// Whether segment [s0, s1] stays more than `margin` away from convex polygon h
// (counter-clockwise): some axis separates them by more than the margin
// (separating axis theorem: the edge normals of h and the segment's normal).
bool apart(const Vec2& s0, const Vec2& s1, const std::vector<Vec2>& h, double margin) {
    auto separated = [&](double nx, double ny) {
        const double len = std::hypot(nx, ny);
        if (!(len > 0)) return false;
        nx /= len;
        ny /= len;
        double hmin = HUGE_VAL, hmax = -HUGE_VAL;
        for (const Vec2& v : h) {
            double x = nx * v.x + ny * v.y;
            hmin = std::min(hmin, x);
            hmax = std::max(hmax, x);
        }
        double a = nx * s0.x + ny * s0.y, b = nx * s1.x + ny * s1.y;
        return std::min(a, b) > hmax + margin || std::max(a, b) < hmin - margin;
    };
    // Any axis that separates proves them apart; these suffice for a convex
    // polygon (its edge normals and the segment's), and the segment's
    // direction covers a hull that degenerated to a point or a segment.
    for (size_t i = 0; i + 1 < h.size() || (h.size() > 2 && i + 1 == h.size()); ++i) {
        const Vec2& p = h[i];
        const Vec2& q = h[(i + 1) % h.size()];
        if (separated(q.y - p.y, p.x - q.x)) return true;
    }
    return separated(s1.y - s0.y, s0.x - s1.x) || separated(s1.x - s0.x, s1.y - s0.y);
}

}  // namespace

PlanarOccluder::PlanarOccluder(const std::vector<std::vector<Vec3>>& rings) {
    // Newell's normal, summed over the rings (holes, wound the other way, subtract).
    Vec3 n;
    for (const auto& r : rings)
        for (size_t i = 0; i < r.size(); ++i) n += cross(r[i], r[(i + 1) % r.size()]);
    const double len = length(n);
    if (!(len > 0) || rings.empty() || rings[0].empty()) return;
    n_ = n / len;
    o_ = rings[0][0];
    d_ = dot(n_, o_);
    orthonormal_basis(n_, t_, b_);
    lo_ = {HUGE_VAL, HUGE_VAL};
    hi_ = {-HUGE_VAL, -HUGE_VAL};
    for (const auto& r : rings) {
        if (r.size() < 3) continue;
        rings_.emplace_back();
        for (const Vec3& v : r) {
            Vec2 p{dot(v - o_, t_), dot(v - o_, b_)};
            rings_.back().push_back(p);
            lo_ = {std::min(lo_.x, p.x), std::min(lo_.y, p.y)};
            hi_ = {std::max(hi_.x, p.x), std::max(hi_.y, p.y)};
        }
    }
}

bool PlanarOccluder::blocks(const Box3& a, const Box3& b, double margin) const {
    if (rings_.empty() || a.empty() || b.empty()) return false;
    auto corners = [](const Box3& box, Vec3* c) {
        for (int k = 0; k < 8; ++k)
            c[k] = Vec3(k & 1 ? box.hi.x : box.lo.x, k & 2 ? box.hi.y : box.lo.y,
                        k & 4 ? box.hi.z : box.lo.z);
    };
    Vec3 ca[8], cb[8];
    double sa[8], sb[8];
    corners(a, ca);
    corners(b, cb);
    for (int k = 0; k < 8; ++k) {
        sa[k] = dot(n_, ca[k]) - d_;
        sb[k] = dot(n_, cb[k]) - d_;
    }
    const double side = sa[0] > 0 ? 1.0 : -1.0;
    for (int k = 0; k < 8; ++k)
        if (side * sa[k] <= margin || side * sb[k] >= -margin) return false;
    // Per thread, reused: this runs once per receiver-luminaire pair.
    thread_local std::vector<Vec2> x, h;
    x.clear();
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            const Vec3 p = ca[i] + (cb[j] - ca[i]) * (sa[i] / (sa[i] - sb[j]));
            const Vec2 q{dot(p - o_, t_), dot(p - o_, b_)};
            // Outside the region's bounding box (with the margin): not inside it.
            if (q.x < lo_.x + margin || q.x > hi_.x - margin || q.y < lo_.y + margin ||
                q.y > hi_.y - margin)
                return false;
            x.push_back(q);
        }
    convex_hull(x, h);
    if (h.empty()) return false;
    // No boundary edge within the margin of the hull (most are far from its box)...
    Vec2 hlo{HUGE_VAL, HUGE_VAL}, hhi{-HUGE_VAL, -HUGE_VAL};
    for (const Vec2& v : h) {
        hlo = {std::min(hlo.x, v.x), std::min(hlo.y, v.y)};
        hhi = {std::max(hhi.x, v.x), std::max(hhi.y, v.y)};
    }
    for (const auto& r : rings_)
        for (size_t i = 0; i < r.size(); ++i) {
            const Vec2 &s0 = r[i], &s1 = r[(i + 1) % r.size()];
            if (std::max(s0.x, s1.x) < hlo.x - margin || std::min(s0.x, s1.x) > hhi.x + margin ||
                std::max(s0.y, s1.y) < hlo.y - margin || std::min(s0.y, s1.y) > hhi.y + margin)
                continue;
            if (!apart(s0, s1, h, margin)) return false;
        }
    // ... and one point of it inside.
    return inside_rings(rings_, h[0]);
}

}  // namespace radsim
