#include "solvers/views/light_tracer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/camera.h"
#include "core/error.h"
#include "core/photometry.h"
#include "solvers/lights/emission_sampler.h"
#include "solvers/views/camera_importance.h"

namespace radsim {

namespace {

constexpr size_t kBlock = 2048;  // paths per block
constexpr size_t kWave = 64;     // blocks traced in parallel, then added in order

}  // namespace

Image render_light(const SceneGeometry& geo, const Camera& cam, const RenderOptions& opt,
                   RenderStats* stats, Image* variance) {
    auto t0 = std::chrono::steady_clock::now();
    const int w = std::max(cam.width, 0), h = std::max(cam.height, 0);
    const int spp = std::max(opt.spp, 1);
    Image img(w, h);
    if (variance) *variance = Image(w, h);
    const size_t pixels = size_t(w) * size_t(h);
    const size_t paths = pixels * size_t(spp);
    const PatchMesh& m = geo.mesh();
    const EmissionSampler emitters(geo, opt.luminaires, opt.power_light_selection);
    const CameraImportance sensor(cam, opt.filter);
    const Vec3 eye = sensor.f.eye;

    SplatFilm film(pixels);  // film.total: each path's sum over the image, for the mean's variance
    const size_t blocks = paths == 0 || emitters.empty() ? 0 : (paths + kBlock - 1) / kBlock;
    std::atomic<size_t> rays{0}, invalid{0};
    std::vector<std::vector<Splat>> wave(kWave);
    std::vector<std::vector<Rgb>> path_totals(kWave);  // per block: each path's image sum

    for (size_t first = 0; first < blocks; first += kWave) {
        const size_t count = std::min(kWave, blocks - first);
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, count, 1), [&](const tbb::blocked_range<size_t>& range) {
                size_t local_rays = 0, local_invalid = 0;
                std::vector<Splat> path_splats;
                for (size_t b = range.begin(); b != range.end(); ++b) {
                    std::vector<Splat>& out = wave[b];
                    out.clear();
                    path_totals[b].clear();
                    if (stop_signal()) continue;
                    const size_t k0 = (first + b) * kBlock, k1 = std::min(paths, k0 + kBlock);
                    for (size_t k = k0; k < k1; ++k) {
                        Rng rng = stream_rng(stream_key(opt.seed, Stream::LightPath,
                                                        uint64_t(opt.first_sample) * pixels + k));
                        const EmittedRay e = emitters.sample(rng);
                        if (!e.valid) continue;
                        path_splats.clear();
                        // Joins the vertex p on patch `patch` to the eye; `weight`
                        // is what it sends towards it per unit G W_j (alpha f, or
                        // L_e / p_A at the emitter's point).
                        auto connect = [&](const Vec3& p, int patch, const Rgb& weight) {
                            const Vec3 o = geo.offset(p, patch);
                            const Vec3 d = eye - o;
                            const double d2 = length2(d);
                            if (!(d2 > 0)) return;
                            const double dist = std::sqrt(d2);
                            const Vec3 to_eye = d / dist;
                            const double cos_x = dot(m.normal[size_t(patch)], to_eye);
                            if (!(cos_x > 0)) return;
                            double px, py, cos_theta;
                            if (!sensor.raster(-to_eye, px, py, cos_theta)) return;
                            ++local_rays;
                            const Rgb pass = geo.segment_transmittance(Ray{o, to_eye, 0.0, dist});
                            if (pass.is_zero()) return;
                            const Rgb v = weight * pass *
                                          (cos_x / (d2 * cos_theta * cos_theta * cos_theta) *
                                           sensor.inv_pixel_area);
                            sensor.splat(px, py, v, [&](size_t pix, const Rgb& x) {
                                path_splats.push_back({pix, x});
                            });
                        };
                        if (e.patch >= 0) connect(e.p, e.patch, e.point_weight);
                        Rgb alpha = e.power,
                            beta(1.0);  // beta: alpha relative to alpha_0, for roulette
                        Ray ray = e.ray;
                        for (int depth = 1; depth <= opt.max_depth; ++depth) {
                            Hit hit;
                            int id = geo.trace(ray, &hit);
                            ++local_rays;
                            Vec3 p;
                            // Each surface met is a vertex: its diffuse reflection
                            // joined to the eye. Clear glass then passes the path
                            // on with probability tau / (tau + rho) (as render_path
                            // does), or reflects it diffusely.
                            for (int pane = 0;; ++pane) {
                                if (id < 0) break;
                                p = ray.org + ray.dir * hit.t;
                                const Rgb& rho = m.reflectance[size_t(id)];
                                if (!rho.is_zero()) connect(p, id, alpha * rho * kInvPi);
                                if (!m.clear(size_t(id)) || pane >= SceneGeometry::kMaxPanes) break;
                                const auto choice = geo.choose_at_pane(id, ray.dir, rng.uniform());
                                alpha = alpha * choice.factor;
                                beta = beta * choice.factor;
                                if (!choice.pass) break;
                                ray = geo.beyond(ray, hit);
                                id = geo.trace(ray, &hit);
                                ++local_rays;
                            }
                            if (id < 0 || depth >= opt.max_depth) break;
                            const Rgb& rho = m.reflectance[size_t(id)];
                            if (rho.is_zero()) break;
                            const Vec3 local =
                                sample_cosine_hemisphere(rng.uniform(), rng.uniform());
                            if (local.z <= 0) break;
                            alpha = alpha * rho;
                            beta = beta * rho;
                            if (opt.russian_roulette && depth >= 3) {
                                const double q = std::min(1.0, beta.max());
                                if (!(rng.uniform() < q)) break;
                                alpha = alpha / q;
                                beta = beta / q;
                            }
                            ray = Ray{geo.offset(p, id), to_world(local, m.normal[size_t(id)]), 0.0,
                                      HUGE_VAL};
                        }
                        // The path's total in each pixel, for the per-pixel variance.
                        const Rgb path_total =
                            SplatFilm::append_sample(path_splats, out, &local_invalid);
                        if (!path_total.is_zero()) path_totals[b].push_back(path_total);
                    }
                }
                rays += local_rays;
                invalid += local_invalid;
            });
        check_stop();
        for (size_t b = 0; b < count; ++b) film.add(wave[b], path_totals[b]);
        if (opt.progress) opt.progress(first + count, blocks);
    }
    const double n = double(paths);
    for (size_t i = 0; i < pixels && paths > 0; ++i) {
        img.pixels[i] = film.sum[i] / n;
        if (variance && paths > 1) {
            // The variance of one path's contribution, over the number of
            // paths, is the pixel's; times spp, so that dividing by spp gives it.
            const Rgb v = (film.sum2[i] - film.sum[i] * film.sum[i] / n) / (n - 1);
            variance->pixels[i] =
                Rgb(std::max(v.r, 0.0), std::max(v.g, 0.0), std::max(v.b, 0.0)) * (double(spp) / n);
        }
    }
    if (stats) {
        // The image mean is (1/N) sum over paths of T_k / pixels, T_k a path's
        // sum over the image: its variance is Var(T) / (N pixels²).
        if (paths > 1 && pixels > 0) {
            const Rgb v = (film.total2 - film.total * film.total / n) / (n - 1);
            stats->mean_variance = Rgb(std::max(v.r, 0.0), std::max(v.g, 0.0), std::max(v.b, 0.0)) /
                                   (n * double(pixels) * double(pixels));
        }
        stats->samples = paths;
        stats->rays = rays;
        stats->invalid_samples = invalid;
        stats->seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return img;
}

}  // namespace radsim
