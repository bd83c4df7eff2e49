#include "solvers/views/path_tracer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/camera.h"
#include "core/error.h"
#include "core/photometry.h"
#include "solvers/lights/sky_light.h"

namespace radsim {

namespace render_detail {

namespace {

constexpr int kTile = 16;

}  // namespace

Image render_image(const Camera& cam, const RenderOptions& opt, const RadianceFn& radiance,
                   RenderStats* stats, Image* variance) {
    auto t0 = std::chrono::steady_clock::now();
    const int w = std::max(cam.width, 0), h = std::max(cam.height, 0);
    const int spp = std::max(opt.spp, 1);
    Image img(w, h);
    if (variance) *variance = Image(w, h);
    const CameraFrame frame = make_camera_frame(cam);
    const int tx = (w + kTile - 1) / kTile, ty = (h + kTile - 1) / kTile;
    const size_t tiles = size_t(tx) * size_t(ty);
    std::atomic<size_t> rays{0}, invalid{0}, done{0};

    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, tiles, 1), [&](const tbb::blocked_range<size_t>& range) {
            size_t local_rays = 0, local_invalid = 0;
            for (size_t t = range.begin(); t != range.end(); ++t) {
                if (stop_signal()) return;
                const int x0 = int(t % size_t(tx)) * kTile, y0 = int(t / size_t(tx)) * kTile;
                for (int y = y0; y < std::min(y0 + kTile, h); ++y)
                    for (int x = x0; x < std::min(x0 + kTile, w); ++x) {
                        const uint64_t pixel = uint64_t(y) * uint64_t(w) + uint64_t(x);
                        // Pixel positions from a scrambled (0,2)-sequence: stratified in 2D.
                        const uint64_t pix_hash =
                            render_detail::sample_seed(opt.seed, pixel, ~0ULL);
                        const uint32_t s1 = uint32_t(pix_hash), s2 = uint32_t(pix_hash >> 32);
                        Rgb sum(0.0), sum2(0.0);
                        int valid = 0;
                        for (int k = 0; k < spp; ++k) {
                            const uint32_t s = opt.first_sample + uint32_t(k);
                            Rng rng(sample_seed(opt.seed, pixel, uint64_t(s)));
                            double jx = van_der_corput(s, s1), jy = sobol2(s, s2);
                            if (opt.filter == PixelFilter::Tent) {
                                jx = 0.5 + tent(jx);
                                jy = 0.5 + tent(jy);
                            }
                            Ray r = camera_ray(frame, x + jx, y + jy);
                            Rgb l = radiance(r, rng, local_rays);
                            if (!std::isfinite(l.r) || !std::isfinite(l.g) || !std::isfinite(l.b)) {
                                ++local_invalid;
                                continue;
                            }
                            sum += l;
                            sum2 += l * l;
                            ++valid;
                        }
                        Rgb mean = valid ? sum / double(valid) : Rgb(0.0);
                        img.at(x, y) = mean;
                        if (variance && valid > 1) {
                            Rgb v = (sum2 - mean * sum) / double(valid - 1);
                            variance->at(x, y) =
                                Rgb(std::max(v.r, 0.0), std::max(v.g, 0.0), std::max(v.b, 0.0));
                        }
                    }
                size_t d = ++done;
                if (opt.progress) opt.progress(d, tiles);
            }
            rays += local_rays;
            invalid += local_invalid;
        });
    check_stop();
    if (stats) {
        stats->samples = size_t(w) * size_t(h) * size_t(spp);
        stats->rays = rays;
        stats->invalid_samples = invalid;
        stats->seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return img;
}

}  // namespace render_detail

namespace {

// The path estimator from a ray leaving a vertex whose continuation had
// density `bsdf_pdf` (0 for a camera ray, which sees emitters unweighted).
Rgb trace_path(const SceneGeometry& geo, const LightSampler& lights, const RenderOptions& opt,
               bool nee, Ray ray, double bsdf_pdf, int first_depth, Rng& rng, size_t& rays) {
    const PatchMesh& m = geo.mesh();
    Rgb L(0.0), beta(1.0);
    for (int depth = first_depth;; ++depth) {
        Hit hit;
        int id = geo.trace(ray, &hit);
        ++rays;
        // Emission seen at patch `e` (hit h): unweighted from the camera or
        // without light sampling, else by MIS against the light sampler's
        // density of the point, in solid angle from the previous vertex.
        auto emitted = [&](size_t e, const Hit& h) {
            if (m.exitance[e].is_zero()) return;
            const Rgb le = m.exitance[e] * kInvPi;
            if (depth == 0 || !nee) {
                L += beta * le;
                return;
            }
            const double cos_l = -dot(ray.dir, m.normal[e]);
            const double pdf_light =
                cos_l > 0 ? lights.pmf(int(e)) / m.area[e] * h.t * h.t / cos_l : 0.0;
            L += beta * le * power_heuristic(bsdf_pdf, pdf_light);
        };
        // Clear glass: the pane's diffuse reflection or, with the probability
        // of its share tau / (tau + rho), straight on through it (a delta
        // lobe: the previous vertex's density still weighs what lies beyond).
        bool on_pane = false;
        for (int pane = 0; id >= 0 && m.clear(size_t(id)) && pane < SceneGeometry::kMaxPanes;
             ++pane) {
            emitted(size_t(id), hit);
            const auto choice = geo.choose_at_pane(id, ray.dir, rng.uniform());
            beta = beta * choice.factor;
            if (!choice.pass) {
                on_pane = true;
                break;
            }
            ray = geo.beyond(ray, hit);
            id = geo.trace(ray, &hit);
            ++rays;
        }
        // The sky, seen by BSDF sampling alone (no light sampling of it: no MIS).
        if (id == SceneGeometry::kMiss && opt.sky) L += beta * opt.sky->radiance(ray.dir);
        if (id < 0) break;  // left the scene, or the black back of a one-sided surface
        const size_t i = size_t(id);
        const Vec3 p = ray.org + ray.dir * hit.t;
        if (!on_pane) emitted(i, hit);
        if (depth >= opt.max_depth) break;
        // Diffusing glazing: a Lambertian lobe on either face, reflection
        // (rho) or transmission (tau, out of the other face: its twin patch),
        // one chosen in proportion to its mean albedo and weighted by its
        // inverse probability. Elsewhere the reflection alone.
        Rgb rho = m.reflectance[i];
        int side = id;
        if (m.diffuses(i)) {
            const Rgb& tau = m.diffuse_transmittance[i];
            const double pt = tau.sum() / (tau.sum() + rho.sum());
            if (rng.uniform() < pt) {
                side = m.twin[i];
                rho = tau / pt;
            } else {
                rho = rho / (1 - pt);
            }
        }
        if (rho.is_zero()) break;
        const Vec3 ns = m.normal[size_t(side)];

        if (nee) L += beta * sample_direct(geo, lights, side, p, rng, true, rays, &rho);
        // A point light cannot be hit by a continuation: light sampling alone, no MIS.
        if (opt.luminaires && !opt.luminaires->empty())
            L += beta * rho *
                 opt.luminaires->sample_irradiance(p, ns, geo.offset(p, side), rng.uniform(),
                                                   &rays) *
                 kInvPi;
        // Nor the sun's parallel beam.
        if (opt.sky)
            L += beta * rho * beam_at(geo, *opt.sky, ns, geo.offset(p, side), &rays) * kInvPi;

        // Cosine-weighted continuation: f cos / pdf = rho.
        double u1 = rng.uniform(), u2 = rng.uniform();
        const Vec3 local = sample_cosine_hemisphere(u1, u2);
        if (local.z <= 0) break;
        bsdf_pdf = cosine_hemisphere_pdf(local.z);
        beta = beta * rho;
        if (opt.russian_roulette && depth >= 3) {
            double q = std::min(1.0, beta.max());
            if (!(rng.uniform() < q)) break;
            beta = beta / q;
        }
        ray = Ray{geo.offset(p, side), to_world(local, ns), 0.0, HUGE_VAL};
    }
    return L;
}

}  // namespace

Image render_path(const SceneGeometry& geo, const Camera& cam, const RenderOptions& opt,
                  RenderStats* stats, Image* variance) {
    const LightSampler lights(geo.mesh(), opt.power_light_selection);
    const bool nee = opt.next_event && !lights.empty();
    auto radiance = [&](const Ray& primary, Rng& rng, size_t& rays) -> Rgb {
        return trace_path(geo, lights, opt, nee, primary, 0.0, 0, rng, rays);
    };
    return render_detail::render_image(cam, opt, radiance, stats, variance);
}

Rgb path_traced_irradiance(const SceneGeometry& geo, const Vec3& at, const Vec3& n, int samples,
                           uint64_t seed, const RenderOptions& opt, size_t* rays_out,
                           double* y_variance) {
    const Vec3 p = geo.sensor_origin(at, n);  // off the surface the point may lie on
    // E = integral of L cos over the hemisphere: light sampling from the point
    // (a floating sensor: no surface, no offset) and cosine-sampled paths, with MIS.
    const PatchMesh& m = geo.mesh();
    const LightSampler lights(m, opt.power_light_selection);
    const bool nee = opt.next_event && !lights.empty();
    Rgb sum(0.0);
    double y_sum = 0, y_sq = 0;  // of each sample's luminance, for y_variance
    size_t rays = 0;
    for (int k = 0; k < samples; ++k) {
        Rng rng = stream_rng(stream_key(seed, Stream::PointSample, uint64_t(k)));
        Rgb sample(0.0);
        if (nee) {
            LightSample ls = lights.sample_point(rng.uniform(), rng.uniform(), rng.uniform());
            Vec3 d = ls.p - p;
            double d2 = length2(d);
            if (ls.patch >= 0 && d2 > 0) {
                Vec3 wi = d / std::sqrt(d2);
                double cs = dot(n, wi), cl = -dot(ls.n, wi);
                if (cs > 0 && cl > 0) {
                    Vec3 q = ls.p + ls.n * geo.epsilon();
                    Vec3 pq = q - p;
                    double len = length(pq);
                    Ray shadow{p, pq / len, 0.0, len - geo.epsilon()};
                    ++rays;
                    const Rgb pass =
                        shadow.tfar <= 0 ? Rgb(1.0) : geo.segment_transmittance(shadow);
                    if (!pass.is_zero()) {
                        double pdf_w = ls.pdf_area * d2 / cl;
                        double w = power_heuristic(pdf_w, cosine_hemisphere_pdf(cs));
                        sample += pass * ls.radiance * (cs * w / pdf_w);
                    }
                }
            }
        }
        // Cosine sampling: L cos / pdf = pi L.
        Vec3 local = sample_cosine_hemisphere(rng.uniform(), rng.uniform());
        if (local.z > 0) {
            Ray r{p, to_world(local, n), geo.point_epsilon(), HUGE_VAL};
            sample +=
                trace_path(geo, lights, opt, nee, r, cosine_hemisphere_pdf(local.z), 1, rng, rays) *
                kPi;
        }
        // The luminaires' direct light: one, chosen by flux, with its shadow
        // ray; and the sun's beam.
        if (opt.luminaires && !opt.luminaires->empty())
            sample += opt.luminaires->sample_irradiance(at, n, p, rng.uniform(), &rays);
        if (opt.sky) sample += beam_at(geo, *opt.sky, n, p, &rays);
        sum += sample;
        const double y = luminance_y(sample);
        y_sum += y;
        y_sq += y * y;
    }
    if (rays_out) *rays_out += rays;
    if (y_variance)
        *y_variance =
            samples > 1 ? std::max(0.0, (y_sq - y_sum * y_sum / samples) / (samples - 1)) : 0.0;
    return sum / double(std::max(samples, 1));
}

}  // namespace radsim
