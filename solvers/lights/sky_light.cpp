#include "solvers/lights/sky_light.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/sampling.h"

namespace radsim {

namespace {

// Mean of pi L_sky over `n` cosine rays around `n_side` from points of patch
// `r` (side 0 its front, 1 its back), rays k0 .. k0+n of the (0,2)-sequence;
// `escaped` counts the rays that left the scene, `through` sums the L_sky
// (not yet times pi) of those that crossed clear glass to it.
Rgb sky_sum(const SceneGeometry& geo, const Sky& sky, int r, int side, const Vec3& n_side,
            const Scramble2& points, const Scramble2& dirs, uint32_t k0, uint32_t n,
            std::vector<Ray>& rays, std::vector<Hit>& hits, uint32_t& escaped, Rgb& through) {
    rays.resize(n);
    hits.resize(n);
    for (uint32_t k = 0; k < n; ++k) {
        double u1, u2, v1, v2;
        sample_02(k0 + k, points, u1, u2);
        sample_02(k0 + k, dirs, v1, v2);
        const Vec3 p = geo.sample_point(r, u1, u2);
        const Vec3 o = side == 0 ? geo.offset(p, r) : p + n_side * geo.epsilon();
        rays[k] = Ray{o, to_world(sample_cosine_hemisphere(v1, v2), n_side), 0.0, HUGE_VAL};
    }
    geo.tracer().intersect_batch(rays.data(), n, hits.data(), false);
    Rgb sum(0.0);
    for (uint32_t k = 0; k < n; ++k) {
        if (!hits[k].hit()) {
            sum += sky.radiance(rays[k].dir);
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
            through += l;
            ++escaped;
        }
    }
    return sum * kPi;
}

}  // namespace

LuminaireShot sky_first_shot(const SceneGeometry& geo, const Sky& sky, uint64_t seed,
                             int first_rays) {
    const PatchMesh& m = geo.mesh();
    LuminaireShot shot;
    shot.irradiance.assign(m.size(), Rgb(0.0));
    std::vector<double> back(m.size(), 0.0), through(m.size(), 0.0);
    const uint32_t n1 = uint32_t(std::max(first_rays, 1)), n2 = 15 * n1;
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
                const Vec3 n = side == 0 ? m.normal[r] : -m.normal[r];
                const Scramble2 points = scrambles(stream_key(seed, Stream::SkyShot, r, 2 * side));
                const Scramble2 dirs =
                    scrambles(stream_key(seed, Stream::SkyShot, r, 2 * side + 1));
                uint32_t escaped = 0;
                Rgb glazed(0.0);
                Rgb sum = sky_sum(geo, sky, int(r), side, n, points, dirs, 0, n1, rays, hits,
                                  escaped, glazed);
                uint32_t total = n1;
                if (escaped > 0 && escaped < n1) {  // a partial view of the sky: more rays
                    sum += sky_sum(geo, sky, int(r), side, n, points, dirs, n1, n2, rays, hits,
                                   escaped, glazed);
                    total += n2;
                }
                local += total;
                const Rgb h = sum / double(total);
                through[r] += kPi * glazed.sum() / 3 / double(total);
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
    }
    // What crossed a pane landed on the pane first: the sky's power in is the rest.
    shot.emitted = shot.front + shot.back - shot.transmitted;
    return shot;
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
    a.rays += b.rays;
}

}  // namespace radsim
