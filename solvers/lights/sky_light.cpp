#include "solvers/lights/sky_light.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/sampling.h"

namespace radsim {

namespace {

// Sum of pi L_sky over `n` cosine rays around `n_side` from points of the
// triangle `tri` of patch `r` (side 0 its front, 1 its back), rays k0 ..
// k0+n of the (0,2)-sequence; `escaped` counts the rays that left the scene,
// `through` sums the L_sky (not yet times pi) of those that crossed clear
// glass to it, `sum2` the squares of the rays' grey pi L_sky.
Rgb sky_sum(const SceneGeometry& geo, const Sky& sky, const Vec3 tri[3], int r, int side,
            const Vec3& n_side, const Scramble2& points, const Scramble2& dirs, uint32_t k0,
            uint32_t n, std::vector<Ray>& rays, std::vector<Hit>& hits, uint32_t& escaped,
            Rgb& through, double& sum2) {
    rays.resize(n);
    hits.resize(n);
    for (uint32_t k = 0; k < n; ++k) {
        double u1, u2, v1, v2;
        sample_02(k0 + k, points, u1, u2);
        sample_02(k0 + k, dirs, v1, v2);
        const Vec3 p = triangle_point(tri[0], tri[1], tri[2], u1, u2);
        const Vec3 o = side == 0 ? geo.offset(p, r) : p + n_side * geo.epsilon();
        rays[k] = Ray{o, to_world(sample_cosine_hemisphere(v1, v2), n_side), 0.0, HUGE_VAL};
    }
    geo.tracer().intersect_batch(rays.data(), n, hits.data(), false);
    Rgb sum(0.0);
    for (uint32_t k = 0; k < n; ++k) {
        if (!hits[k].hit()) {
            const Rgb l = sky.radiance(rays[k].dir);
            sum += l;
            sum2 += std::pow(kPi * l.sum() / 3, 2);
            ++escaped;
            continue;
        }
        // Through clear glass: the sky beyond the panes, by their transmittance.
        const int id = geo.glazed() ? geo.classify(rays[k], hits[k]) : SceneGeometry::kBack;
        if (id < 0 || !geo.mesh().clear(size_t(id))) continue;
        Rgb w(1.0);
        if (geo.trace_glazed(rays[k], nullptr, w, [](int, const Hit&, const Rgb&) {}) ==
            SceneGeometry::kMiss) {
            const Rgb l = w * sky.radiance(rays[k].dir);
            sum += l;
            sum2 += std::pow(kPi * l.sum() / 3, 2);
            through += l;
            ++escaped;
        }
    }
    return sum * kPi;
}

// The sun's beam on side `side` of patch r (normal n_side): E_dn cos times
// the mean of what gets through to the sun (a shadow ray each, clear glass
// passing its transmittance) at stratified points: 16 that decide, then 64
// fresh ones where they disagree (a shadow edge across the patch) or 16
// (fresh too: see the sky's probe below). `through` gains what crossed glass.
Rgb beam_on(const SceneGeometry& geo, const Sky& sky, const Vec3 tri[3], int r, int side,
            const Vec3& n_side, uint64_t key, size_t& rays, Rgb& through) {
    const Rgb e = sky.beam_irradiance(n_side);
    if (e.is_zero()) return Rgb(0.0);
    const Scramble2 sc = scrambles(key);
    auto pass_at = [&](uint32_t k, bool& crossed) {
        double u1, u2;
        sample_02(k, sc, u1, u2);
        const Vec3 p = triangle_point(tri[0], tri[1], tri[2], u1, u2);
        const Vec3 o = side == 0 ? geo.offset(p, r) : p + n_side * geo.epsilon();
        ++rays;
        return geo.segment_transmittance(Ray{o, sky.sun_direction(), 0.0, HUGE_VAL}, &crossed);
    };
    constexpr uint32_t kProbe = 16, kEdge = 64;
    uint32_t lit = 0;
    for (uint32_t k = 0; k < kProbe; ++k) {
        bool crossed;
        lit += !pass_at(k, crossed).is_zero();
    }
    const uint32_t n = lit > 0 && lit < kProbe ? kEdge : kProbe;
    Rgb sum(0.0), glazed(0.0);
    for (uint32_t k = kProbe; k < kProbe + n; ++k) {
        bool crossed = false;
        const Rgb pass = pass_at(k, crossed);
        sum += pass;
        if (crossed) glazed += pass;
    }
    through += e * glazed / double(n);
    return e * sum / double(n);
}

}  // namespace

SkyOnTriangle sky_on_triangle(const SceneGeometry& geo, const Sky& sky, const Vec3 tri[3],
                              int patch, int side, const SkyKeys& keys, int first_rays,
                              size_t& ray_count, std::vector<Ray>& rays, std::vector<Hit>& hits) {
    SkyOnTriangle out;
    const Vec3 n = side == 0 ? geo.mesh().normal[size_t(patch)] : -geo.mesh().normal[size_t(patch)];
    const Scramble2 points = scrambles(keys.points), dirs = scrambles(keys.directions);
    const uint32_t n1 = uint32_t(std::max(first_rays, 1)), n2 = 16 * n1;
    // A probe of n1 rays decides how many rays the estimate takes: n2 where
    // the triangle sees the sky in part (through a window), n1 elsewhere;
    // the estimate's own rays are fresh ones. (Its rays must not be the
    // probe's: a probe that found no sky would answer 0 for every patch that
    // sees it small, and the first rounds of a window's far patches read
    // half their sky, 2-4% of a room's ground light.)
    uint32_t escaped = 0;
    Rgb glazed(0.0);
    double sum2 = 0;
    sky_sum(geo, sky, tri, patch, side, n, points, dirs, 0, n1, rays, hits, escaped, glazed, sum2);
    const uint32_t total = escaped > 0 && escaped < n1 ? n2 : n1;
    glazed = Rgb(0.0);
    sum2 = 0;
    const Rgb sum = sky_sum(geo, sky, tri, patch, side, n, points, dirs, n1, total, rays, hits,
                            escaped, glazed, sum2);
    ray_count += n1 + total;
    out.irradiance = sum / double(total);
    const double mean = out.irradiance.sum() / 3;
    out.sigma = std::sqrt(std::max(0.0, sum2 / total - mean * mean) / total);
    out.through = kPi * glazed.sum() / 3 / double(total);
    if (sky.has_beam()) {
        Rgb beam_glazed(0.0);
        const Rgb beam = beam_on(geo, sky, tri, patch, side, n, keys.beam, ray_count, beam_glazed);
        out.irradiance += beam;
        out.through += beam_glazed.sum() / 3;
        out.sun = beam.sum() / 3;
    }
    return out;
}

LuminaireShot sky_first_shot(const SceneGeometry& geo, const Sky& sky, uint64_t seed,
                             int first_rays) {
    const PatchMesh& m = geo.mesh();
    LuminaireShot shot;
    shot.irradiance.assign(m.size(), Rgb(0.0));
    std::vector<double> back(m.size(), 0.0), through(m.size(), 0.0), sun(m.size(), 0.0);
    tbb::enumerable_thread_specific<size_t> ray_count(0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m.size(), 64), [&](const auto& range) {
        std::vector<Ray> rays;
        std::vector<Hit> hits;
        size_t& local = ray_count.local();
        for (size_t r = range.begin(); r != range.end(); ++r) {
            if (stop_signal()) return;
            // The front of every patch (a two-sided surface's back is its twin,
            // a patch of its own), and the back of a one-sided one, where the
            // light is absorbed.
            for (int side = 0; side < (m.twin[r] < 0 ? 2 : 1); ++side) {
                const Vec3 tri[3] = {m.vertex(r, 0), m.vertex(r, 1), m.vertex(r, 2)};
                const SkyOnTriangle t = sky_on_triangle(
                    geo, sky, tri, int(r), side,
                    {stream_key(seed, Stream::SkyShot, r, 2 * side),
                     stream_key(seed, Stream::SkyShot, r, 2 * side + 1),
                     stream_key(seed, Stream::SunBeam, uint64_t(r), uint64_t(side))},
                    first_rays, local, rays, hits);
                const Rgb& h = t.irradiance;
                through[r] += t.through;
                sun[r] += m.area[r] * t.sun;
                if (side == 0)
                    shot.irradiance[r] = h;
                else
                    back[r] = (h.r + h.g + h.b) / 3;
            }
        }
    });
    check_stop();
    for (size_t t : ray_count) shot.rays += t;
    for (size_t r = 0; r < m.size(); ++r) {
        shot.front += m.area[r] * shot.irradiance[r].sum() / 3;
        shot.back += m.area[r] * back[r];
        shot.transmitted += m.area[r] * through[r];
        shot.sun += sun[r];
    }
    // What crossed a pane landed on the pane first: the sky's power in is the rest.
    shot.emitted = shot.front + shot.back - shot.transmitted;
    return shot;
}

Rgb beam_at(const SceneGeometry& geo, const Sky& sky, const Vec3& n, const Vec3& from,
            size_t* rays) {
    const Rgb e = sky.beam_irradiance(n);
    if (e.is_zero()) return e;
    if (rays) ++*rays;
    return e * geo.segment_transmittance(Ray{from, sky.sun_direction(), 0.0, HUGE_VAL});
}

void add_shot(LuminaireShot& a, const LuminaireShot& b) {
    if (a.irradiance.empty()) a.irradiance.assign(b.irradiance.size(), Rgb(0.0));
    for (size_t i = 0; i < b.irradiance.size(); ++i) a.irradiance[i] += b.irradiance[i];
    a.emitted += b.emitted;
    a.front += b.front;
    a.back += b.back;
    a.escaped += b.escaped;
    a.excess += b.excess;
    a.escaped_rays += b.escaped_rays;
    a.transmitted += b.transmitted;
    a.sun += b.sun;
    a.rays += b.rays;
}

}  // namespace radsim
