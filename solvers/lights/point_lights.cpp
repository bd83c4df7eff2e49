#include "solvers/lights/point_lights.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/photometry.h"
#include "core/sampling.h"

namespace radsim {

PointLights::PointLights(const std::vector<Luminaire>& luminaires, const SceneGeometry& geo)
    : geo_(geo), lum_(luminaires) {
    cdf_.push_back(0);
    for (const Luminaire& l : lum_) {
        lumens_ += l.lumens();
        cdf_.push_back(lumens_);
    }
    for (double& c : cdf_) c = lumens_ > 0 ? c / lumens_ : 0;
}

namespace {

// Irradiance at x (normal n) from a point source at q sending `cd` towards
// x; shadow ray from `from`, stopped a few epsilons short of q (a luminaire
// mounted on a ceiling sits in the ceiling's plane), through clear glass by
// its (grey) transmittance; what crossed a pane is added to *through too.
double point_law(const SceneGeometry& geo, const Luminaire& lum, const Vec3& q, const Vec3& x,
                 const Vec3& n, const Vec3& from, size_t* rays, double* through) {
    const Vec3 d = q - x;
    const double r2 = dot(d, d);
    if (!(r2 > 0)) return 0;
    const Vec3 w = d / std::sqrt(r2);
    const double cos_theta = dot(n, w);
    if (cos_theta <= 0) return 0;
    const double cd = lum.candela(-w);
    if (!(cd > 0)) return 0;
    const Vec3 seg = q - from;
    const double len = length(seg);
    if (!(len > 0)) return 0;
    Ray ray{from, seg, geo.point_epsilon() / len, 1 - 10 * geo.epsilon() / len};
    double pass = 1;
    if (ray.tfar > ray.tnear) {
        if (rays) ++*rays;
        bool crossed = false;
        pass = geo.segment_transmittance(ray, &crossed).sum() / 3;
        if (!(pass > 0)) return 0;
        if (crossed && through) *through += pass * cd * cos_theta / r2;
    }
    return pass * cd * cos_theta / r2;
}

}  // namespace

double PointLights::from_one(size_t l, const Vec3& x, const Vec3& n, const Vec3& from, size_t* rays,
                             double* through) const {
    const Luminaire& lum = lum_[l];
    const PhotometricWeb& web = *lum.web;
    const double size = std::max(web.length, web.width);
    const double dist = length(lum.position - x);
    // Far from the luminous opening (ten times its size: the inverse-square
    // law's error under a Lambertian disc of radius a at distance d is about
    // a^2/d^2, 0.25% for a disc there, 0.34% for a square) it is a point. Nearer, the opening is an
    // area source: an N x N midpoint grid over it (N by distance), each point sending 1/N^2 of the
    // web's intensity (the far-field distribution of every part of the opening; the "near-field"
    // model of lighting programs).
    double crossed = 0;  // of the sum, what crossed clear glass
    if (!(size > 0) || dist >= 10 * size) {
        const double e = point_law(geo_, lum, lum.position, x, n, from, rays, &crossed);
        if (through) *through += crossed / kLuminousEfficacy;
        return e / kLuminousEfficacy;
    }
    const int grid = dist >= 3 * size ? 4 : dist >= size ? 8 : 16;
    double sum = 0;
    for (int i = 0; i < grid; ++i)
        for (int j = 0; j < grid; ++j) {
            double u = (i + 0.5) / grid - 0.5, v = (j + 0.5) / grid - 0.5;
            if (web.round) {  // the disc: concentric map of the square (Shirley & Chiu 1997)
                const double a = 2 * u, b = 2 * v;
                double r, phi;
                if (std::fabs(a) > std::fabs(b)) {
                    r = a;
                    phi = 0.25 * kPi * (b / a);
                } else {
                    r = b;
                    phi = b == 0 ? 0 : 0.5 * kPi - 0.25 * kPi * (a / b);
                }
                u = 0.5 * r * std::cos(phi);
                v = 0.5 * r * std::sin(phi);
            }
            const Vec3 q = lum.position + lum.x * (u * web.length) + lum.y * (v * web.width);
            sum += point_law(geo_, lum, q, x, n, from, rays, &crossed);
        }
    if (through) *through += crossed / (grid * grid) / kLuminousEfficacy;
    return sum / (grid * grid) / kLuminousEfficacy;
}

Rgb PointLights::irradiance(const Vec3& x, const Vec3& n, const Vec3* from, size_t* rays) const {
    double e = 0;
    for (size_t l = 0; l < lum_.size(); ++l) e += from_one(l, x, n, from ? *from : x, rays);
    return Rgb(e);
}

Rgb PointLights::sample_irradiance(const Vec3& x, const Vec3& n, const Vec3& from, double u,
                                   size_t* rays) const {
    if (lum_.empty() || !(lumens_ > 0)) return Rgb(0.0);
    const size_t l = std::min<size_t>(
        lum_.size() - 1, size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin()) - 1);
    const double pmf = cdf_[l + 1] - cdf_[l];
    return pmf > 0 ? Rgb(from_one(l, x, n, from, rays) / pmf) : Rgb(0.0);
}

PointLights::TriangleLight PointLights::on_triangle(size_t l, const Vec3 tri[3], const Vec3& centre,
                                                    double area, int patch, uint64_t key,
                                                    size_t* rays) const {
    const Luminaire& lum = lum_[l];
    const Vec3& n = geo_.mesh().normal[size_t(patch)];
    const bool one_sided = geo_.mesh().twin[size_t(patch)] < 0;
    TriangleLight out;
    // Which side can see the luminaire: its height over the triangle's plane.
    const double side = dot(lum.position - centre, n);
    if (side == 0 || (side < 0 && !one_sided)) return out;
    const double size = std::sqrt(area);
    const double dist = length(lum.position - centre);
    // Stratified points: 16, and more where the luminaire is within a few
    // sizes of the triangle (1/r^2 varies across it).
    const int k_points = dist < 1.5 * size ? 256 : dist < 4 * size ? 64 : 16;
    const Scramble2 sc = scrambles(key);
    double f = 0, f2 = 0, b = 0, t = 0;
    for (int k = 0; k < k_points; ++k) {
        double u1, u2;
        sample_02(uint32_t(k), sc, u1, u2);
        const Vec3 p = triangle_point(tri[0], tri[1], tri[2], u1, u2);
        if (side > 0) {
            const double e = from_one(l, p, n, p + n * geo_.epsilon(), rays, &t);
            f += e;
            f2 += e * e;
        } else {
            b += from_one(l, p, -n, p - n * geo_.epsilon(), rays);
        }
    }
    out.front = f / k_points;
    out.back = b / k_points;
    out.glazed = t / k_points;
    // The mean's standard error, from the points' spread (a (0,2)-sequence's
    // mean errs less: an upper bound).
    out.sigma = std::sqrt(std::max(0.0, f2 / k_points - out.front * out.front) / k_points);
    return out;
}

PointLights::Fate PointLights::fate(size_t l, uint64_t seed, int fate_rays, size_t* rays) const {
    const Luminaire& lum = lum_[l];
    Fate out;
    const Scramble2 sc = scrambles(stream_key(seed, Stream::LuminaireFate, l));
    for (int k = 0; k < fate_rays; ++k) {
        double u1, u2;
        sample_02(uint32_t(k), sc, u1, u2);
        const double z = 1 - 2 * u1, rr = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * u2;
        const Vec3 w{rr * std::cos(phi), rr * std::sin(phi), z};
        const double cd = lum.candela(w);
        if (!(cd > 0)) continue;
        out.all += cd;
        const Ray ray{lum.position, w, geo_.point_epsilon(), HUGE_VAL};
        if (rays) ++*rays;
        Hit hit;
        Rgb pass(1.0);  // through clear glass, by its transmittance
        bool crossed = false;
        if (geo_.trace_glazed(ray, &hit, pass, [&](int, const Hit&, const Rgb&) {
                crossed = true;
            }) == SceneGeometry::kMiss) {
            out.missed += cd * pass.sum() / 3;
            if (crossed) out.missed_glazed += cd * pass.sum() / 3;
        }
    }
    return out;
}

LuminaireShot PointLights::first_shot(uint64_t seed, int fate_rays) const {
    const PatchMesh& m = geo_.mesh();
    LuminaireShot shot;
    shot.irradiance.assign(m.size(), Rgb(0.0));
    std::vector<double> front(m.size()), back(m.size()), glazed(m.size());
    for (size_t l = 0; l < lum_.size(); ++l) {
        check_stop();
        const Luminaire& lum = lum_[l];
        const double watts = lum.lumens() / kLuminousEfficacy;
        shot.emitted += watts;
        tbb::enumerable_thread_specific<size_t> rays(0);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, m.size(), 256), [&](const auto& range) {
            size_t& local = rays.local();
            for (size_t r = range.begin(); r != range.end(); ++r) {
                const Vec3 tri[3] = {m.vertex(r, 0), m.vertex(r, 1), m.vertex(r, 2)};
                const TriangleLight t =
                    on_triangle(l, tri, m.centroid[r], m.area[r], int(r),
                                stream_key(seed, Stream::LuminaireShot, l, r), &local);
                front[r] = t.front;
                back[r] = t.back;
                glazed[r] = t.glazed;
            }
        });
        for (size_t t : rays) shot.rays += t;
        double sum_front = 0, sum_back = 0, sum_glazed = 0;
        for (size_t r = 0; r < m.size(); ++r) {
            sum_front += m.area[r] * front[r];
            sum_back += m.area[r] * back[r];
            sum_glazed += m.area[r] * glazed[r];
        }
        // The escaped flux measured: rays over the sphere, weighted by intensity.
        double all = 0, missed = 0;
        if (fate_rays > 0 && watts > 0) {
            const Fate f = fate(l, seed, fate_rays, &shot.rays);
            all = f.all;
            missed = f.missed;
            if (all > 0) shot.escaped_rays += watts * missed / all;
        }
        // Where none of those rays escaped (a closed room) the surfaces take
        // the whole flux, and the shot is scaled to it (as row_balance.cpp
        // does for the rows of a closed room); elsewhere a shot that sums
        // past the flux (the quadrature's error) is bounded by it.
        // What crossed a pane landed on it too: the flux taken is the rest.
        const double sum = sum_front + sum_back - sum_glazed;
        double scale = 1;
        if (sum > watts) shot.excess += sum - watts;
        if (sum > 0 && (sum > watts || (all > 0 && missed == 0))) scale = watts / sum;
        for (size_t r = 0; r < m.size(); ++r) shot.irradiance[r] += Rgb(scale * front[r]);
        shot.front += scale * sum_front;
        shot.transmitted += scale * sum_glazed;
        shot.back += scale * sum_back;
        shot.escaped += std::max(0.0, watts - scale * sum);
    }
    return shot;
}

}  // namespace radsim
