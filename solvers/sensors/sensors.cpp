#include "solvers/sensors/sensors.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>

#include "core/error.h"
#include "core/photometry.h"
#include "core/progress.h"
#include "core/sampling.h"
#include "solvers/geometry/point_polygon.h"
#include "solvers/lights/direct_light.h"
#include "solvers/lights/light_sampler.h"
#include "solvers/lights/next_event.h"
#include "solvers/lights/sky_light.h"
#include "solvers/sensors/stratified_gather.h"

namespace radsim {

namespace {

// A point's back hits come from a handful of materials: a short list beats a map.
void count_material(std::vector<std::pair<int, uint32_t>>& counts, int material) {
    for (auto& [mat, n] : counts)
        if (mat == material) {
            ++n;
            return;
        }
    counts.emplace_back(material, 1);
}

int most_counted(const std::vector<std::pair<int, uint32_t>>& counts) {
    int best = -1;
    uint32_t most = 0;
    for (auto& [mat, n] : counts)
        if (n > most) best = mat, most = n;
    return best;
}

// What the first gather round saw: most of it the backs of surfaces makes
// the point `inside` (rays into the open sky decide nothing: an open
// scene's points see it).
void record_first_round(SensorReading& r, size_t rays, size_t hits, size_t backs,
                        const std::vector<std::pair<int, uint32_t>>& back_materials) {
    r.inside = 2 * backs > hits && 4 * hits >= rays;
    r.first_rays = uint32_t(rays);
    r.first_hits = uint32_t(hits);
    r.first_backs = uint32_t(backs);
    r.back_material = most_counted(back_materials);
}

// Exact for piecewise-constant radiosity: E = sum_j B_j F_{dA -> j}. No near
// field here: with its one light sample per hit it cost this sum its
// exactness (furnace sensors 2.0 -> 1.988), and nothing occludes the light
// in a convex room.
Rgb exact_reflected(const PatchMesh& m, const std::vector<Rgb>& reflected, const Vec3& x,
                    const Vec3& n) {
    Rgb e(0.0);
    for (size_t j = 0; j < m.size(); ++j) {
        if (reflected[j].is_zero()) continue;
        const Vec3 tri[3] = {m.vertex(uint32_t(j), 0), m.vertex(uint32_t(j), 1),
                             m.vertex(uint32_t(j), 2)};
        e += reflected[j] * point_to_polygon_factor(x, n, tri, 3);
    }
    return e;
}

// The gather's rays of `samples`, cosine-distributed about n from p.
void cosine_rays(const std::vector<StratifiedGather::Sample>& samples, const Vec3& p, const Vec3& n,
                 double tnear, std::vector<Ray>& rv) {
    rv.resize(samples.size());
    for (size_t g = 0; g < samples.size(); ++g)
        rv[g] = Ray{p, to_world(sample_cosine_hemisphere(samples[g].u1, samples[g].u2), n), tnear,
                    HUGE_VAL};
}

}  // namespace

void attribute_back_faces(std::vector<std::vector<SensorReading>>& readings,
                          const std::vector<char>& suspect) {
    for (auto& set : readings)
        for (SensorReading& r : set)
            if (r.inside && r.back_material >= 0 && size_t(r.back_material) < suspect.size() &&
                suspect[size_t(r.back_material)])
                r.inside = false;
}

namespace {

// What a sensor point's gather reads (compute_sensors): the solution's
// reflected radiosity where its rays land, the near field of the patches they
// land close to, clear glass on the way and the sky beyond.
struct PointGather {
    const SceneGeometry& geo;
    const PatchMesh& m;
    const SensorOptions& opt;
    const std::vector<Rgb>& reflected;  // B - M of each patch
    const LightSampler& light_sampler;
    const PointLights* lum;  // null: none
    const Sky* sky;          // null: none
    // Per thread: the gather's rays, hits, samples and back-face counts.
    struct Scratch {
        std::vector<Ray> rv;
        std::vector<Hit> hv;
        std::vector<StratifiedGather::Sample> samples;
        std::vector<std::pair<int, uint32_t>> back_materials;
    };

    // A hit at distance t on patch j is in j's near field.
    bool near(int j, double t) const {
        // (Not on diffusing glazing, whose radiosity also holds its other face's light.)
        return opt.near_field > 0 && !m.reflectance[size_t(j)].is_zero() &&
               !m.diffuses(size_t(j)) &&
               t * t < opt.near_field * opt.near_field * m.area[size_t(j)];
    }
    // A ray that met patch j (hit h) and, where j is clear glass, goes on
    // through it: the panes' own reflected radiosity is added to v, and what
    // the ray meets beyond is returned (h updated) with the panes' transmittance in w.
    int past_glass(const Ray& ray, Hit& h, int j, Rgb& v, Rgb& w) const {
        w = Rgb(1.0);
        if (j < 0 || !m.clear(size_t(j))) return j;
        return geo.trace_glazed(
            ray, &h, w, [&](int g, const Hit&, const Rgb& wg) { v += wg * reflected[size_t(g)]; });
    }
    Rgb reflected_at(const Vec3& x, int j, int level, Rng& rng, size_t& count) const;
    // The reflected irradiance at a point whose rays leave from p (facing
    // n), with its standard error and the first round's back faces in out_k.
    Rgb gather(const Vec3& p, const Vec3& n, uint64_t seed, SensorReading& out_k, Scratch& sc,
               size_t& local) const;
};

// Near field: the reflected radiosity at point x of patch j itself,
// rho_j (H_direct(x) + H_indirect(x)): the direct part from one light
// sample, the indirect one from secondary cosine rays into the solution
// (their B - M: the emission they reach is the light sample's part). A
// secondary ray that lands within the near field of its own patch (in a
// corner, the floor at the foot of a wall) goes one level further, up to
// near_field_depth levels: each level's error is the next one's times rho.
Rgb PointGather::reflected_at(const Vec3& x, int j, int level, Rng& rng, size_t& count) const {
    const Rgb& rho = m.reflectance[size_t(j)];
    Rgb h = light_sampler.empty()
                ? Rgb(0.0)
                : sample_direct(geo, light_sampler, j, x, rng, false, count) * kPi;  // rho H_direct
    if (lum) {  // and the luminaires': one, chosen by flux
        const Vec3& nj = m.normal[size_t(j)];
        h += rho * lum->sample_irradiance(x, nj, geo.offset(x, j), rng.uniform(), &count);
    }
    if (sky)  // and the sun's
        h += rho * beam_at(geo, *sky, m.normal[size_t(j)], geo.offset(x, j), &count);
    Rgb hi(0.0);
    for (int s = 0; s < opt.near_field_rays; ++s) {
        Ray r2{
            geo.offset(x, j),
            to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()), m.normal[size_t(j)]),
            0.0, HUGE_VAL};
        Hit hit;
        Rgb w;
        const int k = past_glass(r2, hit, geo.trace(r2, &hit), hi, w);
        ++count;
        if (k == SceneGeometry::kMiss && sky) hi += w * kPi * sky->radiance(r2.dir);  // as a B
        if (k < 0) continue;
        if (level < opt.near_field_depth && near(k, hit.t))
            hi += w * reflected_at(r2.org + r2.dir * hit.t, k, level + 1, rng, count);
        else
            hi += w * reflected[size_t(k)];
    }
    return h + rho * hi / double(std::max(opt.near_field_rays, 1));
}

// Cosine-weighted gather, E = pi * mean(L) = mean(B) over pdf cos/pi, by
// adaptive stratified sampling (stratified_gather.h): a first round of
// gather_rays, then rounds of as many while the estimate's standard error
// exceeds gather_rel_error of the point's irradiance, up to max_gather_rays,
// and a fresh round with their allocation as the estimate
// (StratifiedGather::run): a point lit only through a door or a slit (a
// small bright patch in a dark hemisphere) gets the rays it needs, where
// they are needed.
Rgb PointGather::gather(const Vec3& p, const Vec3& n, uint64_t seed, SensorReading& out_k,
                        Scratch& sc, size_t& local) const {
    Rng rng = stream_rng(derive_key(seed, 1));
    StratifiedGather gather(opt.gather_rays);
    const double direct_y = luminance_y(out_k.direct);
    auto& rv = sc.rv;
    auto& hv = sc.hv;
    auto& back_materials = sc.back_materials;
    // Of the first round's rays, those that met a surface and those
    // that met a back face.
    size_t hits = 0, backs = 0;
    back_materials.clear();  // (material, back hits) of the first round
    // Traces a round's samples into the gather.
    auto trace_round = [&](const std::vector<StratifiedGather::Sample>& samples, bool first_round) {
        cosine_rays(samples, p, n, geo.point_epsilon(), rv);
        hv.resize(samples.size());
        geo.tracer().intersect_batch(rv.data(), rv.size(), hv.data(), true);
        for (size_t g = 0; g < samples.size(); ++g) {
            const int j = geo.classify(rv[g], hv[g]);
            if (first_round) {
                backs += j == SceneGeometry::kBack;
                hits += j != SceneGeometry::kMiss;
                if (j == SceneGeometry::kBack)
                    count_material(back_materials, m.material[m.geom_patch[size_t(hv[g].prim)]]);
            }
            Rgb v(0.0), w, vault(0.0);
            const int jb = past_glass(rv[g], hv[g], j, v, w);
            if (jb == SceneGeometry::kMiss && sky) {
                const Rgb b = w * kPi * sky->radiance(rv[g].dir);  // as a B
                v += b;
                if (rv[g].dir.z > 0) vault = b;  // the sky, not the ground
            } else if (jb >= 0) {
                v += w * (near(jb, hv[g].t)
                              ? reflected_at(rv[g].org + rv[g].dir * hv[g].t, jb, 1, rng, local)
                              : reflected[size_t(jb)]);
            }
            gather.add(samples[g].stratum, v, luminance_y(v), vault);
        }
        if (first_round) record_first_round(out_k, samples.size(), hits, backs, back_materials);
    };
    // (With no error target the first round is the estimate.)
    const StratifiedGather::Budget budget{opt.max_gather_rays, opt.gather_rel_error, direct_y};
    local += size_t(gather.run(rng, budget, sc.samples, trace_round));
    out_k.std_error = gather.std_error_y();
    out_k.sky = gather.estimate_part();
    local += size_t(gather.rays());
    return gather.estimate();
}

}  // namespace

std::vector<std::vector<SensorReading>> compute_sensors(
    const SceneGeometry& geo, const std::vector<SensorSet>& sets, const std::vector<Rgb>& B,
    const SensorOptions& opt, size_t* rays_out, const PointLights* luminaires, const Sky* sky,
    const SceneGeometry* emitters) {
    const PatchMesh& m = geo.mesh();
    // The reflected part of each patch's radiosity; emission is counted as direct light.
    std::vector<Rgb> reflected(m.size());
    for (size_t j = 0; j < m.size(); ++j)
        reflected[j] = B.empty() ? Rgb(0.0) : B[j] - m.exitance[j];
    std::vector<std::vector<SensorReading>> out(sets.size());
    DirectLight lights(emitters ? *emitters : geo, true, opt.shaft_culling);
    lights.confirm_hidden(true);
    const LightSampler light_sampler(m, true);
    const PointLights* lum = luminaires && !luminaires->empty() ? luminaires : nullptr;
    const PointGather pg{geo, m, opt, reflected, light_sampler, lum, sky};
    PenumbraTarget penumbra;  // the direct light's visibility, to the gather's precision
    penumbra.first_rays = 2 * opt.visibility_rays;
    penumbra.max_rays = std::max(opt.visibility_rays, opt.max_visibility_rays);
    penumbra.rel = opt.gather_rel_error;
    std::atomic<size_t> rays{0};
    size_t total = 0;
    for (auto& set : sets) total += set.points.size();
    progress_begin("sensors", total, "points");
    for (size_t s = 0; s < sets.size(); ++s) {
        const auto& pts = sets[s].points;
        out[s].resize(pts.size());
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, pts.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
                PointGather::Scratch sc;
                size_t local = 0;
                for (size_t k = r.begin(); k != r.end(); ++k) {
                    if (stop_signal()) return;
                    // Rays leave from p (epsilon() off a surface the sensor lies on); the
                    // closed forms are those of the sensor's own position x.
                    const Vec3 n = pts[k].normal, x = pts[k].position, p = geo.sensor_origin(x, n);
                    const uint64_t seed = stream_key(opt.seed, Stream::SensorPoint, s, k);
                    SensorReading& out_k = out[s][k];
                    out_k.direct = lights.irradiance(x, n, seed, opt.visibility_rays, &local, &p,
                                                     opt.gather_rel_error > 0 ? &penumbra : nullptr,
                                                     &out_k.direct_std_error);
                    if (lum) out_k.direct += lum->irradiance(x, n, &p, &local);
                    if (sky) out_k.direct += beam_at(geo, *sky, n, p, &local);
                    if (B.empty() && !sky) continue;
                    Rgb ind(0.0);
                    if (!sky && geo.sees_all_unoccluded(p)) {
                        ind = exact_reflected(m, reflected, x, n);
                    } else {
                        ind = pg.gather(p, n, seed, out_k, sc, local);
                    }
                    out_k.indirect = ind;
                    progress_add();
                }
                rays += local;
            });
        check_stop();
    }
    if (rays_out) *rays_out += rays;
    return out;
}

}  // namespace radsim
