#include "solvers/views/photon_mapper.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/photometry.h"
#include "solvers/lights/emission_sampler.h"
#include "solvers/lights/light_sampler.h"
#include "solvers/lights/next_event.h"
#include "solvers/views/photon_map.h"

namespace radsim {

namespace {

constexpr size_t kBlock = 4096;  // photon paths per block, kept in block order

// The photon paths' landings: every surface a path reaches, with the power
// it brings, divided by the number of paths (Jensen 2001, §5.1).
std::vector<Photon> trace_photons(const SceneGeometry& geo, const EmissionSampler& em,
                                  const RenderOptions& opt, size_t paths, size_t& rays) {
    const PatchMesh& m = geo.mesh();
    const size_t blocks = (paths + kBlock - 1) / kBlock;
    std::vector<std::vector<Photon>> out(blocks);
    std::atomic<size_t> ray_count{0};
    const double scale = 1.0 / double(std::max<size_t>(paths, 1));
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
            size_t local = 0;
            for (size_t b = r.begin(); b != r.end(); ++b) {
                if (stop_signal()) return;
                for (size_t k = b * kBlock; k < std::min(paths, (b + 1) * kBlock); ++k) {
                    Rng rng = stream_rng(stream_key(opt.seed, Stream::PhotonPath, k));
                    const EmittedRay e = em.sample(rng);
                    if (!e.valid) continue;
                    Rgb alpha = e.power * scale, rel(1.0);
                    Ray ray = e.ray;
                    for (int depth = 1; depth <= opt.max_depth; ++depth) {
                        Hit hit;
                        int id = geo.trace(ray, &hit);
                        ++local;
                        Vec3 p;
                        for (int pane = 0;; ++pane) {
                            if (id < 0) break;
                            p = ray.org + ray.dir * hit.t;
                            out[b].push_back({p, m.normal[size_t(id)], alpha});
                            if (!m.clear(size_t(id)) || pane >= SceneGeometry::kMaxPanes) break;
                            const auto choice = geo.choose_at_pane(id, ray.dir, rng.uniform());
                            alpha = alpha * choice.factor;
                            rel = rel * choice.factor;
                            if (!choice.pass) break;
                            ray = geo.beyond(ray, hit);
                            id = geo.trace(ray, &hit);
                            ++local;
                        }
                        if (id < 0 || depth >= opt.max_depth) break;
                        const Rgb& rho = m.reflectance[size_t(id)];
                        if (rho.is_zero()) break;
                        const Vec3 local_dir =
                            sample_cosine_hemisphere(rng.uniform(), rng.uniform());
                        if (local_dir.z <= 0) break;
                        alpha = alpha * rho;
                        rel = rel * rho;
                        if (opt.russian_roulette && depth >= 3) {
                            const double q = std::min(1.0, rel.max());
                            if (!(rng.uniform() < q)) break;
                            alpha = alpha / q;
                            rel = rel / q;
                        }
                        ray = Ray{geo.offset(p, id), to_world(local_dir, m.normal[size_t(id)]), 0.0,
                                  HUGE_VAL};
                    }
                }
            }
            ray_count += local;
        });
    check_stop();
    rays += ray_count;
    size_t total = 0;
    for (const auto& v : out) total += v.size();
    std::vector<Photon> photons;
    photons.reserve(total);
    for (const auto& v : out) photons.insert(photons.end(), v.begin(), v.end());
    return photons;
}

// Follows a ray through clear panes as render_path does (a pane passes it
// with probability tau / (tau + rho), else reflects it): the surface it
// ends on, or kMiss / kBack.
int trace_through_panes(const SceneGeometry& geo, Ray& ray, Hit& hit, Rgb& beta, Rng& rng,
                        size_t& rays) {
    const PatchMesh& m = geo.mesh();
    int id = geo.trace(ray, &hit);
    ++rays;
    for (int pane = 0; id >= 0 && m.clear(size_t(id)) && pane < SceneGeometry::kMaxPanes; ++pane) {
        const auto choice = geo.choose_at_pane(id, ray.dir, rng.uniform());
        beta = beta * choice.factor;
        if (!choice.pass) break;
        ray = geo.beyond(ray, hit);
        id = geo.trace(ray, &hit);
        ++rays;
    }
    return id;
}

}  // namespace

PhotonMapper::PhotonMapper(const SceneGeometry& geo, const RenderOptions& opt) : geo_(geo) {
    auto t0 = std::chrono::steady_clock::now();
    const EmissionSampler emitters(geo, opt.luminaires, opt.power_light_selection);
    const size_t paths = emitters.empty() ? 0 : std::max<size_t>(opt.photons, 1);
    map_ = std::make_unique<PhotonMap>(trace_photons(geo, emitters, opt, paths, stats_.rays),
                                       opt.photon_lookup);
    stats_.photons = map_->size();
    stats_.paths = paths;
    stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

PhotonMapper::~PhotonMapper() = default;

Image render_photon(const SceneGeometry& geo, const Camera& cam, const RenderOptions& opt,
                    RenderStats* stats, Image* variance) {
    const PhotonMapper mapper(geo, opt);
    Image img = mapper.render(cam, opt, stats, variance);
    if (stats) {
        stats->rays += mapper.stats().rays;
        stats->seconds += mapper.stats().seconds;
    }
    return img;
}

Image PhotonMapper::render(const Camera& cam, const RenderOptions& opt, RenderStats* stats,
                           Image* variance) const {
    const SceneGeometry& geo = geo_;
    const PatchMesh& m = geo.mesh();
    const LightSampler lights(m, opt.power_light_selection);
    const PhotonMap& map = *map_;
    auto radiance = [&](const Ray& primary, Rng& rng, size_t& rays) -> Rgb {
        Ray ray = primary;
        Hit hit;
        Rgb beta(1.0);
        const int id = trace_through_panes(geo, ray, hit, beta, rng, rays);
        if (id < 0) return Rgb(0.0);
        const size_t i = size_t(id);
        const Vec3 p = ray.org + ray.dir * hit.t, n = m.normal[i];
        Rgb L = beta * m.exitance[i] * kInvPi;  // an emitter seen directly
        const Rgb& rho = m.reflectance[i];
        if (rho.is_zero() || opt.max_depth < 1) return L;
        // Direct light: the emitters by light sampling (MIS against the
        // gather ray), the luminaires by the inverse-square law.
        if (!lights.empty()) L += beta * sample_direct(geo, lights, id, p, rng, true, rays);
        if (opt.luminaires && !opt.luminaires->empty())
            L += beta * rho *
                 opt.luminaires->sample_irradiance(p, n, geo.offset(p, id), rng.uniform(), &rays) *
                 kInvPi;
        // The gather ray: f cos / pdf = rho.
        const Vec3 local = sample_cosine_hemisphere(rng.uniform(), rng.uniform());
        if (local.z <= 0) return L;
        Ray g{geo.offset(p, id), to_world(local, n), 0.0, HUGE_VAL};
        Hit gh;
        Rgb gbeta = beta * rho;
        const int gid = trace_through_panes(geo, g, gh, gbeta, rng, rays);
        if (gid < 0) return L;
        const size_t j = size_t(gid);
        if (!m.exitance[j].is_zero() && !lights.empty()) {
            const double cos_l = -dot(g.dir, m.normal[j]);
            const double pdf_light =
                cos_l > 0 ? lights.pmf(gid) / m.area[j] * gh.t * gh.t / cos_l : 0.0;
            L += gbeta * m.exitance[j] * kInvPi *
                 power_heuristic(cosine_hemisphere_pdf(local.z), pdf_light);
        }
        if (opt.max_depth >= 2) {
            const Vec3 y = g.org + g.dir * gh.t;
            L += gbeta * m.reflectance[j] * kInvPi * map.irradiance(y, m.normal[j]);
        }
        return L;
    };
    return render_detail::render_image(cam, opt, radiance, stats, variance);
}

}  // namespace radsim
