#include "solvers/views/bidirectional.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/camera.h"
#include "core/error.h"
#include "core/photometry.h"
#include "solvers/lights/emission_sampler.h"
#include "solvers/views/camera_importance.h"

namespace radsim {

namespace {

constexpr int kBlockPixels = 64;  // pixels per block (all their samples)
constexpr size_t kWave = 64;      // blocks traced in parallel, then added in order

enum class Kind : uint8_t { Camera, Patch, Luminaire };

struct Vertex {
    Kind kind = Kind::Patch;
    Vec3 p, n;  // position; the front normal of a patch
    int patch = -1, luminaire = -1;
    // Camera subpath: the throughput to here (1 at the first hit). Light
    // subpath: at the source, EmittedRay::point_weight; beyond, the power
    // alpha the path carries into the vertex.
    Rgb beta;
};

class Tracer {
  public:
    Tracer(const SceneGeometry& geo, const EmissionSampler& em, const CameraImportance& cam,
           const RenderOptions& opt)
        : geo_(geo), m_(geo.mesh()), em_(em), cam_(cam), opt_(opt) {
        camera_dir_scale_ = cam.inv_pixel_area / (double(cam.w) * double(cam.h));  // 1 / A
    }

    // Extends `path` from `ray` (carrying beta) by diffuse bounces, to at
    // most `max_vertices` vertices: clear panes passed or reflected from as
    // render_path does, Russian roulette from the fourth bounce on.
    void walk(Ray ray, Rgb beta, size_t max_vertices, Rng& rng, std::vector<Vertex>& path,
              size_t& rays) const {
        Rgb rel(1.0);  // beta relative to its start, for the roulette
        for (int bounce = 0; path.size() < max_vertices; ++bounce) {
            Hit hit;
            int id = geo_.trace(ray, &hit);
            ++rays;
            for (int pane = 0; id >= 0 && m_.clear(size_t(id)) && pane < SceneGeometry::kMaxPanes;
                 ++pane) {
                const auto choice = geo_.choose_at_pane(id, ray.dir, rng.uniform());
                beta = beta * choice.factor;
                rel = rel * choice.factor;
                if (!choice.pass) break;
                ray = geo_.beyond(ray, hit);
                id = geo_.trace(ray, &hit);
                ++rays;
            }
            if (id < 0) return;
            Vertex v;
            v.p = ray.org + ray.dir * hit.t;
            v.n = m_.normal[size_t(id)];
            v.patch = id;
            v.beta = beta;
            path.push_back(v);
            const Rgb& rho = m_.reflectance[size_t(id)];
            if (rho.is_zero() || path.size() >= max_vertices) return;
            const Vec3 local = sample_cosine_hemisphere(rng.uniform(), rng.uniform());
            if (local.z <= 0) return;
            beta = beta * rho;  // f cos / pdf
            rel = rel * rho;
            if (opt_.russian_roulette && bounce >= 3) {
                const double q = std::min(1.0, rel.max());
                if (!(rng.uniform() < q)) return;
                beta = beta / q;
                rel = rel / q;
            }
            ray = Ray{geo_.offset(v.p, id), to_world(local, v.n), 0.0, HUGE_VAL};
        }
    }

    // The area density of `to` when sampled from `from` (Veach Eq. 8.10:
    // the solid-angle density times cos at `to` over d²): the camera by
    // its image, a luminaire by its web, a patch (a source or a surface:
    // Lambertian either way) by the cosine.
    double pdf_area(const Vertex& from, const Vertex& to) const {
        const Vec3 d = to.p - from.p;
        const double d2 = length2(d);
        if (!(d2 > 0)) return 0;
        const Vec3 w = d / std::sqrt(d2);
        const double cos_to = to.kind == Kind::Patch ? std::fabs(dot(to.n, w)) : 1.0;
        double pdf_w = 0;
        switch (from.kind) {
            case Kind::Camera: {
                const double c = dot(w, cam_.f.forward);
                pdf_w = c > 0 ? camera_dir_scale_ / (c * c * c) : 0.0;
                break;
            }
            case Kind::Luminaire:
                pdf_w = em_.luminaire_direction_pdf(from.luminaire, w);
                break;
            case Kind::Patch:
                pdf_w = std::fabs(dot(from.n, w)) * kInvPi;
                break;
        }
        return pdf_w * cos_to / d2;
    }

    // The power-heuristic weight of strategy s on the path x_0 .. x_{n-1}
    // (x_0 the source, x_{n-1} the camera).
    double mis_weight(const Vertex* const* x, int n, int s) const {
        // p_fwd[i]: density of x_i from the light side; p_rev[i]: from the camera side.
        double p_fwd[kMaxPath], p_rev[kMaxPath];
        p_fwd[0] = x[0]->kind == Kind::Luminaire ? 1.0 : em_.patch_pdf(x[0]->patch);
        for (int i = 1; i <= n - 2; ++i) p_fwd[i] = pdf_area(*x[i - 1], *x[i]);
        for (int i = n - 2; i >= 0; --i) p_rev[i] = pdf_area(*x[i + 1], *x[i]);
        const bool luminaire = x[0]->kind == Kind::Luminaire;
        auto valid = [&](int k) {
            if (k == 0) return !luminaire;                  // a camera path cannot hit a luminaire
            if (k == n - 1) return !(luminaire && n == 2);  // nor see it
            return true;
        };
        auto strategy_pdf = [&](int k) {
            double p = 1;
            for (int i = 0; i < k; ++i) p *= p_fwd[i];
            for (int i = k; i <= n - 2; ++i) p *= p_rev[i];
            return p;
        };
        const double ps = strategy_pdf(s);
        if (!(ps > 0)) return 0;
        double sum = 0;
        for (int k = 0; k < n; ++k)
            if (valid(k)) {
                const double r = strategy_pdf(k) / ps;
                sum += r * r;
            }
        return sum > 0 ? 1 / sum : 0;
    }

    // The camera subpath through raster point (x, y): the eye's vertex,
    // then its walk.
    void camera_subpath(double x, double y, size_t max_vertices, Rng& rng,
                        std::vector<Vertex>& path, size_t& rays) const {
        Vertex eye;
        eye.kind = Kind::Camera;
        eye.p = cam_.f.eye;
        eye.beta = Rgb(1.0);
        path.push_back(eye);
        walk(camera_ray(cam_.f, x, y), Rgb(1.0), max_vertices, rng, path, rays);
    }

    // The light subpath: the source's vertex, then its walk (none when
    // the emitters' sample fails).
    void light_subpath(size_t max_vertices, Rng& rng, std::vector<Vertex>& path,
                       size_t& rays) const {
        const EmittedRay e = em_.sample(rng);
        if (!e.valid) return;
        Vertex src;
        src.kind = e.patch >= 0 ? Kind::Patch : Kind::Luminaire;
        src.p = e.p;
        src.patch = e.patch;
        src.luminaire = e.luminaire;
        if (e.patch >= 0) src.n = m_.normal[size_t(e.patch)];
        src.beta = e.point_weight;
        path.push_back(src);
        walk(e.ray, e.power, max_vertices, rng, path, rays);
    }

    // Strategy s = 0: the camera path's last vertex v on an emitter.
    Rgb emitter_hit(const Vertex& v) const {
        if (v.kind != Kind::Patch) return Rgb(0.0);
        return v.beta * m_.exitance[size_t(v.patch)] * kInvPi;
    }

    // Strategy t = 1: the light path's vertex v (its s-th, 1 the source)
    // seen by the camera, landing at raster point (*rx, *ry).
    Rgb camera_join(const Vertex& v, int s, double* rx, double* ry, size_t& rays) const {
        if (v.kind != Kind::Patch) return Rgb(0.0);
        const Vec3 o = geo_.offset(v.p, v.patch);
        const Vec3 d = cam_.f.eye - o;
        const double d2 = length2(d);
        if (!(d2 > 0)) return Rgb(0.0);
        const double dist = std::sqrt(d2);
        const Vec3 to_eye = d / dist;
        const double cos_x = dot(v.n, to_eye);
        double cos_theta;
        if (!(cos_x > 0) || !cam_.raster(-to_eye, *rx, *ry, cos_theta)) return Rgb(0.0);
        const Rgb f = s == 1 ? Rgb(1.0) : m_.reflectance[size_t(v.patch)] * kInvPi;
        if (f.is_zero()) return Rgb(0.0);
        ++rays;
        const Rgb pass = geo_.segment_transmittance(Ray{o, to_eye, 0.0, dist});
        return v.beta * f * pass *
               (cos_x / (d2 * cos_theta * cos_theta * cos_theta) * cam_.inv_pixel_area);
    }

    // Strategies s, t >= 1 (t >= 2): light vertex lv (the s-th) joined to
    // camera vertex cv by a shadow ray.
    Rgb vertex_join(const Vertex& cv, const Vertex& lv, int s, size_t& rays) const {
        const Rgb fc = m_.reflectance[size_t(cv.patch)] * kInvPi;
        if (fc.is_zero()) return Rgb(0.0);
        const Vec3 oc = geo_.offset(cv.p, cv.patch);
        const Vec3 ol = lv.kind == Kind::Patch ? geo_.offset(lv.p, lv.patch) : lv.p;
        const Vec3 d = ol - oc;
        const double d2 = length2(d);
        if (!(d2 > 0)) return Rgb(0.0);
        const double dist = std::sqrt(d2);
        const Vec3 wv = d / dist;  // camera vertex -> light vertex
        const double cos_c = dot(cv.n, wv);
        if (!(cos_c > 0)) return Rgb(0.0);
        Rgb light(0.0);
        double g = 0;
        if (lv.kind == Kind::Luminaire) {
            light = lv.beta * em_.luminaire_intensity(lv.luminaire, -wv);
            g = cos_c / d2;
        } else {
            const double cos_l = -dot(lv.n, wv);
            if (!(cos_l > 0)) return Rgb(0.0);
            light = s == 1 ? lv.beta : lv.beta * m_.reflectance[size_t(lv.patch)] * kInvPi;
            g = cos_c * cos_l / d2;
        }
        if (light.is_zero()) return Rgb(0.0);
        ++rays;
        // A luminaire's point is not on a surface: the shadow ray stops short
        // of it as point_lights.h's does.
        const double end =
            lv.kind == Kind::Patch ? dist - geo_.epsilon() : dist - 10 * geo_.epsilon();
        const Rgb pass = end > 0 ? geo_.segment_transmittance(Ray{oc, wv, 0.0, end}) : Rgb(1.0);
        return cv.beta * fc * light * pass * g;
    }

    static constexpr int kMaxPath = 160;

    const SceneGeometry& geo_;
    const PatchMesh& m_;
    const EmissionSampler& em_;
    const CameraImportance& cam_;
    const RenderOptions& opt_;
    double camera_dir_scale_ = 0;
};

}  // namespace

Image render_bidirectional(const SceneGeometry& geo, const Camera& cam, const RenderOptions& opt,
                           RenderStats* stats, Image* variance) {
    auto t0 = std::chrono::steady_clock::now();
    const int w = std::max(cam.width, 0), h = std::max(cam.height, 0);
    const int spp = std::max(opt.spp, 1);
    Image img(w, h);
    if (variance) *variance = Image(w, h);
    const size_t pixels = size_t(w) * size_t(h);
    const size_t samples = pixels * size_t(spp);
    const double n_samples = double(samples);
    const EmissionSampler emitters(geo, opt.luminaires, opt.power_light_selection);
    const CameraImportance sensor(cam, opt.filter);
    const Tracer tracer(geo, emitters, sensor, opt);
    // Vertices of a whole path: the camera's max_depth + 1 hits, its eye
    // and the source (render_path's limit), within the weights' arrays.
    const int max_path = std::min(std::max(opt.max_depth, 0) + 2, Tracer::kMaxPath);

    std::vector<Rgb> own(pixels, Rgb(0.0)), own2(pixels, Rgb(0.0));  // t >= 2, per sample
    // t = 1, per sample; film.total: each sample's share of the image mean.
    SplatFilm film(pixels);
    const size_t blocks = (pixels + kBlockPixels - 1) / kBlockPixels;
    std::atomic<size_t> rays{0}, invalid{0};
    std::vector<std::vector<Splat>> wave_splats(kWave);
    std::vector<std::vector<Rgb>> wave_totals(kWave);
    const bool lit = !emitters.empty();

    for (size_t first = 0; first < blocks; first += kWave) {
        const size_t count = std::min(kWave, blocks - first);
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, count, 1), [&](const tbb::blocked_range<size_t>& range) {
                size_t local_rays = 0, local_invalid = 0;
                std::vector<Vertex> cpath, lpath;
                std::vector<Splat> sample_splats;
                const Vertex* x[Tracer::kMaxPath];
                for (size_t b = range.begin(); b != range.end(); ++b) {
                    std::vector<Splat>& out = wave_splats[b];
                    std::vector<Rgb>& totals = wave_totals[b];
                    out.clear();
                    totals.clear();
                    if (stop_signal()) continue;
                    const size_t p0 = (first + b) * kBlockPixels,
                                 p1 = std::min(pixels, p0 + kBlockPixels);
                    for (size_t pixel = p0; pixel < p1; ++pixel) {
                        const int px = int(pixel % size_t(w)), py = int(pixel / size_t(w));
                        const uint64_t pix_hash =
                            render_detail::sample_seed(opt.seed, pixel, ~0ULL);
                        const uint32_t s1 = uint32_t(pix_hash), s2 = uint32_t(pix_hash >> 32);
                        for (int k = 0; k < spp; ++k) {
                            const uint32_t sample = opt.first_sample + uint32_t(k);
                            Rng rng(render_detail::sample_seed(opt.seed, pixel, uint64_t(sample)));
                            Rng lrng = stream_rng(
                                stream_key(opt.seed, Stream::BidirPath, pixel, uint64_t(sample)));
                            double jx = van_der_corput(uint32_t(sample), s1),
                                   jy = sobol2(uint32_t(sample), s2);
                            if (opt.filter == PixelFilter::Tent) {
                                jx = 0.5 + render_detail::tent(jx);
                                jy = 0.5 + render_detail::tent(jy);
                            }
                            cpath.clear();
                            tracer.camera_subpath(px + jx, py + jy, size_t(max_path), rng, cpath,
                                                  local_rays);
                            // The light subpath.
                            lpath.clear();
                            if (lit)
                                tracer.light_subpath(size_t(max_path - 1), lrng, lpath, local_rays);
                            Rgb a(0.0);  // this sample's t >= 2 strategies, for its own pixel
                            sample_splats.clear();
                            for (int t = 1; t <= int(cpath.size()); ++t)
                                for (int s = 0; s <= int(lpath.size()); ++s) {
                                    const int n = s + t;
                                    if (n < 2 || n > max_path || (t == 1 && s == 0)) continue;
                                    double rx = 0, ry = 0;
                                    Rgb c = s == 0   ? tracer.emitter_hit(cpath[size_t(t - 1)])
                                            : t == 1 ? tracer.camera_join(lpath[size_t(s - 1)], s,
                                                                          &rx, &ry, local_rays)
                                                     : tracer.vertex_join(cpath[size_t(t - 1)],
                                                                          lpath[size_t(s - 1)], s,
                                                                          local_rays);
                                    if (c.is_zero()) continue;
                                    // The path in light-to-camera order, for the weight.
                                    for (int i = 0; i < s; ++i) x[i] = &lpath[size_t(i)];
                                    for (int j = 0; j < t; ++j)
                                        x[s + j] = &cpath[size_t(t - 1 - j)];
                                    const double wgt = tracer.mis_weight(x, n, s);
                                    c = c * wgt;
                                    if (!std::isfinite(c.r) || !std::isfinite(c.g) ||
                                        !std::isfinite(c.b)) {
                                        ++local_invalid;
                                        continue;
                                    }
                                    if (t == 1)
                                        sensor.splat(rx, ry, c, [&](size_t pix, const Rgb& v) {
                                            sample_splats.push_back({pix, v});
                                        });
                                    else
                                        a += c;
                                }
                            own[pixel] += a;
                            own2[pixel] += a * a;
                            // The sample's splats, merged per pixel (for their variance).
                            const Rgb splat_sum =
                                SplatFilm::append_sample(sample_splats, out, &local_invalid);
                            totals.push_back(a + splat_sum / double(std::max<size_t>(pixels, 1)));
                        }
                    }
                }
                rays += local_rays;
                invalid += local_invalid;
            });
        check_stop();
        for (size_t b = 0; b < count; ++b) {
            film.add(wave_splats[b], wave_totals[b]);
        }
        if (opt.progress) opt.progress(first + count, blocks);
    }
    auto clamp0 = [](const Rgb& v) {
        return Rgb(std::max(v.r, 0.0), std::max(v.g, 0.0), std::max(v.b, 0.0));
    };
    for (size_t i = 0; i < pixels; ++i) {
        img.pixels[i] = own[i] / double(spp) + film.sum[i] / n_samples;
        if (variance) {
            // The pixel's: its own samples' variance over spp, plus the
            // splats' per-sample variance over all samples; times spp.
            Rgb v(0.0);
            if (spp > 1)
                v += clamp0((own2[i] - own[i] * own[i] / double(spp)) / double(spp - 1)) /
                     double(spp);
            if (samples > 1)
                v += clamp0((film.sum2[i] - film.sum[i] * film.sum[i] / n_samples) /
                            (n_samples - 1)) /
                     n_samples;
            variance->pixels[i] = v * double(spp);
        }
    }
    if (stats) {
        if (samples > 1)
            stats->mean_variance =
                clamp0((film.total2 - film.total * film.total / n_samples) / (n_samples - 1)) /
                n_samples;
        stats->samples = samples;
        stats->rays = rays;
        stats->invalid_samples = invalid;
        stats->seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return img;
}

}  // namespace radsim
