#include "solvers/hierarchical/link_estimate.h"

#include <algorithm>
#include <cmath>

#include "core/photometry.h"
#include "core/sampling.h"
#include "solvers/geometry/point_polygon.h"

namespace radsim {

namespace {
constexpr int kPoints = 4;  // receiver points, one visibility ray each

// The centroid and the three points halfway between it and the corners:
// their spread sees the kernel vary across the receiver.
void four_points(const Vec3* t, Vec3* x) {
    x[0] = (t[0] + t[1] + t[2]) * (1.0 / 3.0);
    for (int k = 0; k < 3; ++k) x[k + 1] = (t[k] + x[0]) * 0.5;
}
void receiver_points(const HNode& p, Vec3* x) { four_points(p.v, x); }

// The four-point rule (four_points) on each of the 4^depth triangles
// that splitting t by its edge midpoints depth times makes: their mean.
template <class Kernel>
double quadrature(const Kernel& kernel, const Vec3* t, int depth) {
    if (depth == 0) {
        Vec3 x[kPoints];
        four_points(t, x);
        double f = 0;
        for (const Vec3& p : x) f += kernel(p);
        return f / kPoints;
    }
    const Vec3 ab = (t[0] + t[1]) * 0.5, bc = (t[1] + t[2]) * 0.5, ca = (t[2] + t[0]) * 0.5;
    const Vec3 quarters[4][3] = {{t[0], ab, ca}, {ab, t[1], bc}, {ca, bc, t[2]}, {ab, bc, ca}};
    double f = 0;
    for (const auto& q : quarters) f += quadrature(kernel, q, depth - 1);
    return f / 4;
}

// Whether the segment is blocked by a surface other than those of the two
// regions it joins (a grazing segment may touch its own end planes in single
// precision).
bool blocked(const SceneGeometry& geo, const Ray& ray, int region_a, int region_b) {
    if (!geo.tracer().occluded(ray)) return false;
    const Hit hit = geo.tracer().intersect(ray);
    if (!hit.hit()) return false;
    const int r = geo.mesh().region[geo.mesh().geom_patch[size_t(hit.prim)]];
    return r != region_a && r != region_b;
}

// What of the light along the segment gets through: 0 where it is blocked
// (blocked()), the transmittance of the clear panes it crosses (grey, by
// their angle), else 1.
double passes(const SceneGeometry& geo, const Ray& ray, int region_a, int region_b) {
    if (!geo.glazed()) return blocked(geo, ray, region_a, region_b) ? 0.0 : 1.0;
    if (!geo.tracer().occluded(ray)) return 1.0;
    const double t = geo.segment_transmittance(ray).sum() / 3;
    if (t > 0) return t;
    return blocked(geo, ray, region_a, region_b) ? 0.0 : 1.0;
}

// The largest factor by which a point x (unit normal n) can gather from
// cluster c: over its box, the receiver's cosine is at most the largest
// n . (corner - x) over the box's nearest distance d, and its projected area
// at most P(d_c) + A theta (each element's cosine changes by at most the
// angle theta that the box's sphere subtends), so F <= P cos / (pi d²).
// With the centre's direction alone a floor's cluster holding the lamp over
// it gave the floor far from the lamp nothing of the lamp (its centre lies
// almost in the floor's plane): that floor read 29% dark, the balance 6% off
// (tests/test_error_estimate.cpp).
double cluster_bound(const Hierarchy& h, uint32_t c, const Vec3& x, const Vec3& n) {
    const HNode& q = h.nodes[c];
    const Box3& b = q.box;
    const Vec3 nearest = vmin(vmax(x, b.lo), b.hi);
    const double d2 = length2(nearest - x);
    double num = 0;
    for (int corner = 0; corner < 8; ++corner) {
        const Vec3 v{corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y,
                     corner & 4 ? b.hi.z : b.lo.z};
        num = std::max(num, dot(n, v - x));
    }
    if (!(num > 0)) return 0.0;
    if (!(d2 > 0)) return 1.0;  // the point lies in the box (a factor is at most 1)
    const Vec3 to = x - q.centre;
    const double r = length(to);
    const double theta = r > q.radius ? std::asin(q.radius / r) : kPi / 2;
    const double p = std::min(q.area, h.projected_area(c, to * (1.0 / r)) + q.area * theta);
    const double cos_hi = std::min(1.0, num / std::sqrt(d2));
    return std::min(1.0, p * cos_hi / (kPi * d2));
}

// What the rays between a link's two sides found (estimate_link): the
// visible fraction for the factor, and the oracle's own.
struct LinkVisibility {
    double vis = 1, vis_decide = 1, uncertainty = 0;
    uint8_t partial = 0;  // Link::partial
};

// `x`: the points of the side the quadrature ran over (the receiver, or the
// source where `flip`), `ns` its normal.
LinkVisibility link_visibility(const Hierarchy& h, const SceneGeometry& geo, uint32_t recv,
                               uint32_t src, bool flip, const Vec3* x, const Vec3& ns, double f0,
                               uint64_t seed, LinkCounters& counters) {
    const HNode& p = h.nodes[recv];
    const HNode& q = h.nodes[src];
    const Vec3& np = h.normal(recv);
    const bool emits = !q.cluster && h.exitance(src).sum() > 0;
    LinkVisibility v;
    Rng rng = stream_rng(stream_key(seed, Stream::HierarchyLink, recv, src));
    const double eps = geo.epsilon();
    const int region_p = h.region(recv);
    const uint32_t far_side = flip ? recv : src;
    // Two independent sets of four rays: the first estimates the visible
    // fraction (F), the second gives everything the oracle decides by
    // (F_decide, err, partial). Deciding from the estimate's own rays
    // would bias the links kept: one whose rays all happened to be
    // blocked would be kept at zero, and one whose rays saw through
    // re-estimated by its children, so that light through doors and gaps
    // would be lost on average (and cluster links, whose F the oracle
    // read, were kept 12% low in the two-rooms test).
    // (Through clear glass a ray passes its transmittance.)
    double open[2] = {0, 0}, lo = 1, hi = 0;
    double cluster_mc = 0;
    for (int k = 0; k < 2 * kPoints; ++k) {
        const Vec3& from = x[k % kPoints];
        // A cluster's points are drawn from its elements that face the
        // point (by rejection, 8 tries): the light comes from those, and
        // rays to the others' backs would be blocked by the cluster itself.
        int element = -1;
        Vec3 y;
        const bool estimate = k < kPoints;
        for (int attempt = 0; attempt < (estimate ? 1 : 8); ++attempt) {
            const double u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
            y = h.sample(far_side, u0, u1, u2, &element);
            if (!h.nodes[far_side].cluster || dot(h.coarse().normal[size_t(element)], from - y) > 0)
                break;
        }
        const Vec3 ny = h.coarse().normal[size_t(element)];
        const Vec3 a = from + ns * eps, b = y + ny * eps;
        Ray ray{a, b - a, 0.0, 1.0};
        const int near_region = flip ? h.region(src) : region_p;
        const double pass = passes(geo, ray, near_region, h.coarse().region[size_t(element)]);
        open[k / kPoints] += pass;
        if (!estimate) lo = std::min(lo, pass), hi = std::max(hi, pass);
        if (estimate && pass > 0 && q.cluster) {
            // The cluster's factor itself, by Monte Carlo over its area
            // (unbiased where only a part of it is seen, as through a door).
            const Vec3 d = y - from;
            const double r2 = length2(d);
            const double ce = std::max(0.0, -dot(ny, d)), cp = std::max(0.0, dot(np, d));
            if (r2 > 0) cluster_mc += pass * q.area * ce * cp / (kPi * r2 * r2);
        }
    }
    counters.rays += 2 * kPoints;
    v.vis = open[0] / kPoints;
    // For a cluster, the visible fraction that makes the Monte Carlo
    // factor: F = f0 vis.
    if (q.cluster) v.vis = f0 > 0 ? cluster_mc / kPoints / f0 : 0.0;
    v.vis_decide = open[1] / kPoints;
    // (Rays through a pane and beside it differ by less than half: the
    // pane's edge is not a shadow's.)
    if (hi - lo > 0.5) {
        // A shadow boundary crosses the pair: the oracle splits it until
        // the parts are seen or hidden whole, or are too small to matter.
        v.partial = 1;
        v.uncertainty = std::min(v.vis_decide, 1 - v.vis_decide);
    }
    // A lamp's light whose rays all agree but whose shaft holds a
    // surface may still cross a shadow's edge that the rays missed (a
    // sliver of the lamp seen past a block): the receiver is split down
    // to the resolution area, so that what the link carries is not
    // spread over a shadow by push-pull (the source is not split for it).
    if (emits && !v.partial && !geo.shaft_clear(p.box, q.box, h.region(recv), h.region(src)))
        v.partial = 2;
    // Rays that all agree leave a random error (a small blocker between
    // them) that averages out over a receiver's many links; it is not a
    // reason to refine.
    return v;
}
}  // namespace

Link estimate_link(const Hierarchy& h, const SceneGeometry& geo, uint32_t recv, uint32_t src,
                   uint64_t seed, LinkCounters& counters) {
    const HNode& p = h.nodes[recv];
    const HNode& q = h.nodes[src];
    const Vec3& np = h.normal(recv);
    Link link;
    link.src = src;
    ++counters.links;
    // Either side inside a closed room and the other beyond its box: nothing
    // passes between them (closed_rooms.h), exactly, and no ray is needed.
    const int room_p = h.room(recv), room_q = h.room(src);
    if ((room_p >= 0 && room_p != room_q && !geo.rooms().box(room_p).overlaps(q.box)) ||
        (room_q >= 0 && room_q != room_p && !geo.rooms().box(room_q).overlaps(p.box))) {
        ++counters.culled;
        return link;
    }

    // Quadrature over the smaller of two surfaces, the closed form over the
    // larger (the kernel is smoother over the smaller one; near and touching
    // pairs are where this matters), with reciprocity A_p F_pq = A_q F_qp.
    // A cluster source is integrated over the receiver.
    const bool flip = !q.cluster && q.area < p.area;
    const HNode& s = flip ? q : p;
    const Vec3& ns = flip ? h.normal(src) : np;
    const Vec3* other = flip ? p.v : q.v;
    const double scale = flip ? q.area / p.area : 1.0;
    // The kernel at points of s: four (the centroid and halfway to each
    // corner), and for a near pair sixteen (the same four on each quarter).
    // The mean of the finer rule is the factor and its difference from the
    // coarser one the quadrature's error (as adaptive quadrature estimates it).
    auto kernel = [&](const Vec3& x) {
        if (!q.cluster) return scale * point_to_polygon_factor(x, ns, other, 3);
        // E = I cos / r² with I = B P(d) / pi: the factor is P(d) cos / (pi r²).
        const Vec3 d = x - q.centre;
        const double r2 = length2(d);
        const double r = std::sqrt(r2);
        if (!(r > 0)) return 0.0;
        const double cos_p = std::max(0.0, -dot(np, d) / r);
        return h.projected_area(src, d * (1.0 / r)) * cos_p / (kPi * r2);
    };
    Vec3 x[kPoints];
    receiver_points(s, x);
    double f[kPoints], fsum = 0;
    for (int k = 0; k < kPoints; ++k) {
        f[k] = kernel(x[k]);
        fsum += f[k];
    }
    const double fc = f[0];
    double f0 = fsum / kPoints;
    // What the link's one value misses: how far the kernel moves across the
    // receiver (pushed down, the mean reaches every part of it), as twice the
    // largest step from the centroid to the points halfway to the corners.
    double across = 0;
    if (!flip) {
        for (int k = 1; k < kPoints; ++k) across = std::max(across, 2 * std::fabs(f[k] - fc));
    } else {
        Vec3 xr[kPoints];
        receiver_points(p, xr);
        const double c0 = point_to_polygon_factor(xr[0], np, q.v, 3);
        for (int k = 1; k < kPoints; ++k)
            across =
                std::max(across, 2 * std::fabs(point_to_polygon_factor(xr[k], np, q.v, 3) - c0));
    }
    double spread = std::max(std::fabs(f0 - fc), across);
    const double dist = length(p.centre - q.centre);
    if (!q.cluster && dist < 2 * (p.radius + q.radius)) {
        // A near or touching pair: the four-point rule on the quarters of s,
        // then on their quarters, and once more where the two still differ
        // by 2% (the kernel is steep by a shared edge).
        double coarse = f0, fine = quadrature(kernel, s.v, 1);
        for (int depth = 2; depth <= 3; ++depth) {
            coarse = fine;
            fine = quadrature(kernel, s.v, depth);
            if (std::fabs(fine - coarse) <= 0.02 * fine) break;
        }
        spread = std::fabs(fine - coarse) + across;
        f0 = fine;
    }
    if (q.cluster) {
        // The elements of a cluster lie up to its radius from its centre, so
        // 1/r² and the cosines vary by about 2 R / r over it.
        spread += f0 * (dist > 0 ? std::min(1.0, 2 * q.radius / dist) : 1.0);
        // And at most the kernel's largest value over the cluster's box
        // (cluster_bound): the centre's direction alone misjudges a cluster
        // whose area lies mostly in the receiver's plane.
        for (int k = 0; k < kPoints; ++k)
            spread = std::max(spread, cluster_bound(h, src, x[k], np) - f0);
        // A receiver within the cluster's sphere sees it at any angle.
        if (dist <= q.radius + p.radius) spread = std::max(spread, f0 + 1.0);
    }
    if (!(f0 > 0) && !(spread > 0)) return link;
    // A cluster behind one planar surface (occluder.h): the first few
    // surfaces on the way from the receiver's centre to the cluster's are
    // asked, as DirectLight does for lamps behind walls.
    if (q.cluster && !geo.convex() &&
        geo.certainly_blocked(p.centre + np * geo.epsilon(), q.centre, p.box, q.box, -1,
                              h.region(recv), &counters.rays)) {
        ++counters.culled;
        return link;
    }

    // Visibility: vis for the factor, vis_decide for the oracle.
    const LinkVisibility v =
        geo.convex() ? LinkVisibility{}
                     : link_visibility(h, geo, recv, src, flip, x, ns, f0, seed, counters);
    link.partial = v.partial;
    link.F = float(f0 * v.vis);
    link.F_decide = float(f0 * v.vis_decide);
    link.err = float(spread * v.vis_decide + f0 * v.uncertainty);
    // A cluster's factor is a four-sample Monte Carlo estimate: its error is
    // about half the unoccluded factor whatever the samples saw, so a cluster
    // link is kept only where that much is too small to matter.
    if (q.cluster) link.err = float(spread + 0.5 * f0);
    // The receiver's part of the error.
    link.err_receiver = std::min(link.err, float(across * v.vis_decide));
    return link;
}

}  // namespace radsim
