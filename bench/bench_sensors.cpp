// `radsim bench sensors`: is every sensor point within 2% of the truth?
//
// bench effort compares all points of a scene at once against a path-traced
// reference of fixed length, so at a dim point the reference's own noise can
// be larger than the error it is meant to show. Here each point gets a
// reference long enough to decide, point by point, the question the
// radiosity issue asks: is radsim's irradiance within 2% of the converged
// value?
//
// Per scene, as the user has it (settings from the file): one radsim run,
// then path tracing at each sensor point (path_traced_irradiance, which shares
// nothing with the radiosity sensors but the ray tracer) in rounds. Round 0
// gives every point 40k samples; each later round doubles the samples of the
// points still undecided, up to 64x. With e the relative error and s the
// reference's relative standard error, a point passes when |e| + 3s <= 2%,
// fails when |e| - 3s >= 2%, and is otherwise undecided. Points dimmer than
// 1e-3 of the scene's brightest are left out (as bench effort's max does).
// Behind the sensors, the patches: 1000 drawn with probability proportional
// to area x B (what sensors see most), each one's reflected radiosity B - M
// against the path-traced mean of rho E over 64 random points of the patch
// (64 samples each), split into the direct part (depth 1) and the rest; the
// ratios of the sums, and the mean per-patch ratio with its standard error.
// (This found the coincident surfaces of the FZK-Haus' IFC products, counted
// twice until the mesher cut them: its patches' reflected light beyond the
// direct was 2.9% low.) A hierarchy's leaves have no stored matrix to split
// their light by: their whole reflected radiosity is compared. Tables:
// OUT/sensor_patches.csv, and OUT/sensor_patch_rows.csv with each patch drawn
// (where it lies, radsim's and the path tracer's reflected Y).
// For the points that fail or stay undecided, the light is split: the direct
// part against path tracing to depth 1 (light sampling and emitter hits from
// the point itself, same samples), the rest against the difference.
// Table: OUT/sensors.csv, one line per point.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <tuple>

#include "bench/bench.h"
#include "bench/bench_util.h"
#include "core/error.h"
#include "core/photometry.h"
#include "core/sampling.h"
#include "core/scene_reader.h"
#include "pipeline/bundled_data.h"
#include "pipeline/pipeline.h"
#include "solvers/views/path_tracer.h"

namespace radsim {

namespace {

struct PointReference {
    double sum = 0;  // of the batch means x their samples (luminance)
    double sq = 0;   // of the samples' luminance variance x (samples - 1)
    long samples = 0;
    double mean() const { return samples > 0 ? sum / samples : 0; }
    // Standard error of the mean, pooled over the batches (the batches'
    // own means differ only by noise, so the within-batch variance suffices).
    double sigma() const { return samples > 1 ? std::sqrt(sq / (samples - 1) / samples) : 0; }
};

enum class Verdict { Pass, Fail, Undecided, Dim };

Verdict verdict(double radsim, const PointReference& r, double bright, double limit) {
    const double ref = r.mean();
    if (!(ref > 1e-3 * bright)) return Verdict::Dim;
    const double e = std::fabs(radsim - ref) / ref, s = r.sigma() / ref;
    if (e + 3 * s <= limit) return Verdict::Pass;
    if (e - 3 * s >= limit) return Verdict::Fail;
    return Verdict::Undecided;
}

const char* name_of(Verdict v) {
    switch (v) {
        case Verdict::Pass:
            return "pass";
        case Verdict::Fail:
            return "fail";
        case Verdict::Undecided:
            return "undecided";
        default:
            return "dim";
    }
}

struct PatchCheck {
    size_t patches = 0;
    bool split = false;            // direct and rest apart (a stored matrix)
    double direct = 0, rest = 0;   // sum radsim / sum path-traced
    double mean = 0, mean_se = 0;  // per-patch ratio of B - M
    // Per patch drawn: index, radsim's and the path tracer's reflected Y.
    std::vector<std::tuple<int, double, double>> rows;
};

// Without a stored matrix (a hierarchy), the patches' whole reflected
// radiosity against the path tracer's, not split.
PatchCheck check_patches(const SceneGeometry& geo, const RunResult& run, int count) {
    const PatchMesh& m = geo.mesh();
    const std::vector<Rgb>& B = run.solution.radiosity;
    PatchCheck c;
    c.split = size_t(run.ff.G.rows()) == m.size();
    if (B.size() != m.size() || (!c.split && !run.hierarchical))
        return c;  // matrix-free: no stored rows
    std::vector<double> cdf(m.size());
    double acc = 0;
    for (size_t j = 0; j < m.size(); ++j) {
        if (m.exitance[j].is_zero() && !m.reflectance[j].is_zero())
            acc += m.area[j] * luminance_y(B[j]);
        cdf[j] = acc;
    }
    if (!(acc > 0)) return c;
    Rng pick_rng(0x9a7c4, 1);
    std::vector<int> pick(static_cast<size_t>(count));
    for (int& j : pick)
        j = int(std::lower_bound(cdf.begin(), cdf.end(), pick_rng.uniform() * acc) - cdf.begin());
    std::vector<double> rd(pick.size()), rr(pick.size()), pd(pick.size()), pr(pick.size());
    // The luminaires and the sky light the paths as they lit the run.
    RenderOptions all, direct;
    all.luminaires = direct.luminaires = run.point_lights.get();
    all.sky = direct.sky = run.sky.get();
    direct.max_depth = 1;
    tbb::parallel_for(size_t(0), pick.size(), [&](size_t q) {
        if (stop_signal()) return;
        const int j = pick[q];
        Rgb hd(0.0);  // radsim's direct part: sum over the emitters of G_je M_e / A_j
        if (c.split) {
            for (Eigen::SparseMatrix<float, Eigen::RowMajor, int>::InnerIterator it(run.ff.G, j);
                 it; ++it)
                hd += m.exitance[size_t(it.col())] * double(it.value());
            hd = hd / m.area[j];
            // The luminaires' and the sky's first shot is direct light too.
            if (!run.luminaires.irradiance.empty()) hd += run.luminaires.irradiance[size_t(j)];
        }
        rd[q] = luminance_y(m.reflectance[j] * hd);
        rr[q] = luminance_y(B[j] - m.exitance[j]) - rd[q];
        Rng rng(0x9a7c5, q + 1);
        double t = 0, d = 0;
        const int points = 64, samples = 64;
        for (int k = 0; k < points; ++k) {
            const Vec3 x = geo.sample_point(j, rng.uniform(), rng.uniform());
            const uint64_t seed = 0x9a7c60000ULL + q * points + uint64_t(k);
            t += luminance_y(m.reflectance[j] *
                             path_traced_irradiance(geo, x, m.normal[j], samples, seed, all));
            if (c.split)
                d += luminance_y(m.reflectance[j] * path_traced_irradiance(geo, x, m.normal[j],
                                                                           samples, ~seed, direct));
        }
        pd[q] = d / points;
        pr[q] = (t - d) / points;
    });
    check_stop();
    double srd = 0, spd = 0, srr = 0, spr = 0, s1 = 0, s2 = 0;
    size_t n = 0;
    for (size_t q = 0; q < pick.size(); ++q) {
        c.rows.emplace_back(pick[q], rd[q] + rr[q], pd[q] + pr[q]);
        srd += rd[q];
        spd += pd[q];
        srr += rr[q];
        spr += pr[q];
        if (pd[q] + pr[q] > 0) {
            const double x = (rd[q] + rr[q]) / (pd[q] + pr[q]);
            s1 += x;
            s2 += x * x;
            ++n;
        }
    }
    c.patches = pick.size();
    c.direct = spd > 0 ? srd / spd : 0;
    c.rest = spr > 0 ? srr / spr : 0;
    c.mean = n ? s1 / n : 0;
    c.mean_se = n > 1 ? std::sqrt(std::max(0.0, s2 / n - c.mean * c.mean) / (n - 1)) : 0;
    return c;
}

}  // namespace

int bench_sensors(const std::string& out, const std::vector<std::string>& scenes, double scale,
                  bool defaults, bool hierarchical) {
    using namespace bench;
    const double limit = 0.02;
    const int first = 40000, rounds = 6;  // 40k, then doubled up to 64 x 40k
    std::ofstream csv(out + "/sensors.csv"), pcsv(out + "/sensor_patches.csv");
    pcsv << "scene,patches,direct_ratio,rest_ratio,mean_ratio,mean_ratio_se\n";
    std::ofstream rcsv(out + "/sensor_patch_rows.csv");
    rcsv << "scene,patch,x,y,z,nx,ny,nz,area,radsim_Y,reference_Y\n";
    csv << "scene,set,index,x,y,z,nx,ny,nz,radsim_Y,reference_Y,reference_rel_sigma,samples,rel_"
           "error,verdict\n";
    std::printf("%-12s %6s %6s %6s %9s %6s %10s %9s %9s %8s %8s\n", "scene", "points", "pass",
                "fail", "undecided", "dim", "samples", "rel_rms", "max_err", "radsim_s", "ref_s");
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    for (const std::string& name : scenes) {
        Scene scene = read_scene_file(bench_scene_file(data, name));
        if (defaults) scene.settings.max_patch_area_given = false;
        if (scale != 1) scale_scene(scene, scale);
        RunOptions ro;
        ro.settings = scene.settings;
        if (hierarchical) ro.settings.hierarchical = true;
        ro.estimate_error = true;  // and how often the truth lies inside it
        double t0 = now();
        RunResult run;
        run_pipeline(scene, ro, run);
        const double t_radsim = now() - t0;
        std::vector<Rgb> got = flatten(run.sensors);
        std::vector<Rgb> got_direct;
        for (auto& set : run.sensors)
            for (auto& r : set) got_direct.push_back(r.direct);
        std::vector<double> bound;  // the run's error estimate per point (error_estimate.h)
        for (auto& set : run.error_estimate.bound)
            bound.insert(bound.end(), set.begin(), set.end());
        struct At {
            size_t set, index;
            Vec3 p, n;
        };
        std::vector<At> at;
        for (size_t s = 0; s < scene.sensor_sets.size(); ++s)
            for (size_t i = 0; i < scene.sensor_sets[s].points.size(); ++i)
                at.push_back({s, i, scene.sensor_sets[s].points[i].position,
                              scene.sensor_sets[s].points[i].normal});
        if (at.empty()) continue;

        // The reference on the run's own geometry: the surfaces are the
        // scene's whatever the patch size, and so is the emitted light.
        const SceneGeometry& geo = *run.geometry;
        std::vector<PointReference> ref(at.size());
        std::vector<char> todo(at.size(), 1);
        t0 = now();
        RenderOptions po;
        po.luminaires = run.point_lights.get();
        po.sky = run.sky.get();
        for (int round = 0; round <= rounds; ++round) {
            const int samples = round == 0 ? first : first << (round - 1);
            tbb::parallel_for(size_t(0), at.size(), [&](size_t k) {
                if (!todo[k] || stop_signal()) return;
                double var = 0;
                // A seed per point and round, apart from every run's own.
                const uint64_t seed = 0x5e750000ULL + uint64_t(k) * 64 + uint64_t(round);
                const Rgb e =
                    path_traced_irradiance(geo, at[k].p, at[k].n, samples, seed, po, nullptr, &var);
                ref[k].sum += luminance_y(e) * samples;
                ref[k].sq += var * (samples - 1);
                ref[k].samples += samples;
            });
            check_stop();
            double bright = 0;
            for (const PointReference& r : ref) bright = std::max(bright, r.mean());
            size_t left = 0;
            for (size_t k = 0; k < at.size(); ++k) {
                todo[k] = verdict(luminance_y(got[k]), ref[k], bright, limit) == Verdict::Undecided;
                left += todo[k];
            }
            if (left == 0) break;
        }
        const double t_ref = now() - t0;
        const PatchCheck pc = check_patches(geo, run, 1000);
        if (pc.patches && pc.split)
            std::printf(
                "  %s: %zu patches, reflected radiosity radsim / path traced: direct %.4f, the "
                "rest %.4f; per "
                "patch %.4f +- %.4f\n",
                name.c_str(), pc.patches, pc.direct, pc.rest, pc.mean, pc.mean_se);
        else if (pc.patches)
            std::printf(
                "  %s: %zu leaves, reflected radiosity radsim / path traced: all %.4f; per leaf "
                "%.4f +- %.4f\n",
                name.c_str(), pc.patches, pc.rest, pc.mean, pc.mean_se);
        pcsv << name << "," << pc.patches << "," << (pc.split ? pc.direct : NAN) << "," << pc.rest
             << "," << pc.mean << "," << pc.mean_se << "\n";
        for (const auto& [j, radsim, traced] : pc.rows) {
            const Vec3 c = geo.mesh().centroid[size_t(j)], nn = geo.mesh().normal[size_t(j)];
            rcsv << name << "," << j << "," << c.x << "," << c.y << "," << c.z << "," << nn.x << ","
                 << nn.y << "," << nn.z << "," << geo.mesh().area[size_t(j)] << "," << radsim << ","
                 << traced << "\n";
        }
        double bright = 0;
        for (const PointReference& r : ref) bright = std::max(bright, r.mean());
        // The direct part's reference (path tracing to depth 1, as many samples
        // as the point's reference) for the points that fail or stay undecided.
        std::vector<double> ref_direct(at.size(), -1);
        tbb::parallel_for(size_t(0), at.size(), [&](size_t k) {
            const Verdict v = verdict(luminance_y(got[k]), ref[k], bright, limit);
            if ((v != Verdict::Fail && v != Verdict::Undecided) || stop_signal()) return;
            RenderOptions direct_only;
            direct_only.max_depth = 1;
            direct_only.luminaires = run.point_lights.get();
            direct_only.sky = run.sky.get();
            ref_direct[k] = luminance_y(path_traced_irradiance(
                geo, at[k].p, at[k].n, int(std::min(ref[k].samples, 1L << 30)), 0xd1ec7ULL + k,
                direct_only));
        });
        check_stop();
        size_t count[4] = {0, 0, 0, 0};
        long total_samples = 0;
        double sq = 0, norm = 0, worst = 0;
        // The error estimate against the truth: |y - r| within the bound once
        // the reference's own noise (3 sigma) is allowed for.
        size_t judged = 0, inside = 0;
        std::vector<double> ratio, bound_rel;
        for (size_t k = 0; k < at.size(); ++k) {
            const double y = luminance_y(got[k]), r = ref[k].mean();
            const Verdict v = verdict(y, ref[k], bright, limit);
            ++count[int(v)];
            total_samples += ref[k].samples;
            const double e = r > 0 ? (y - r) / r : 0;
            if (v != Verdict::Dim) {
                sq += (y - r) * (y - r);
                norm += r * r;
                worst = std::max(worst, std::fabs(e));
                if (k < bound.size() && std::isfinite(bound[k])) {
                    const double s3 = 3 * ref[k].sigma(),
                                 allowed = std::sqrt(bound[k] * bound[k] + s3 * s3);
                    ++judged;
                    inside += std::fabs(y - r) <= allowed;
                    ratio.push_back(allowed > 0 ? std::fabs(y - r) / allowed : 0);
                    bound_rel.push_back(bound[k] / y);
                }
            }
            const At& a = at[k];
            csv << name << "," << scene.sensor_sets[a.set].name << "," << a.index << "," << a.p.x
                << "," << a.p.y << "," << a.p.z << "," << a.n.x << "," << a.n.y << "," << a.n.z
                << "," << y << "," << r << "," << (r > 0 ? ref[k].sigma() / r : 0) << ","
                << ref[k].samples << "," << e << "," << name_of(v) << "\n";
            if (v == Verdict::Fail || v == Verdict::Undecided) {
                const double rd = ref_direct[k];
                const double yd = luminance_y(got_direct[k]);
                std::printf(
                    "  %s %s[%zu] at (%.4g %.4g %.4g) n (%.2g %.2g %.2g): radsim %.5g, reference "
                    "%.5g "
                    "+- %.2f%% (%ld samples): %+.2f%%, %s; direct %.5g vs %.5g (%+.2f%%), the rest "
                    "%.5g vs "
                    "%.5g (%+.2f%%)\n",
                    name.c_str(), scene.sensor_sets[a.set].name.c_str(), a.index, a.p.x, a.p.y,
                    a.p.z, a.n.x, a.n.y, a.n.z, y, r, 100 * ref[k].sigma() / r, ref[k].samples,
                    100 * e, name_of(v), yd, rd, rd > 0 ? 100 * (yd - rd) / rd : 0.0, y - yd,
                    r - rd, r - rd > 0 ? 100 * ((y - yd) - (r - rd)) / (r - rd) : 0.0);
            }
        }
        std::printf("%-12s %6zu %6zu %6zu %9zu %6zu %10ld %9.4f %9.4f %8.1f %8.1f\n", name.c_str(),
                    at.size(), count[0], count[1], count[2], count[3], total_samples,
                    norm > 0 ? std::sqrt(sq / norm) : 0.0, worst, t_radsim, t_ref);
        if (judged > 0) {
            std::sort(ratio.begin(), ratio.end());
            std::sort(bound_rel.begin(), bound_rel.end());
            std::printf(
                "  %s: error estimate: the truth within the bound at %zu of %zu points; bound "
                "median %.2f%%, largest %.2f%%; error / bound median %.2f, largest %.2f; %zu "
                "patches, the estimate %.2f s of %.2f s\n",
                name.c_str(), inside, judged, 100 * bound_rel[judged / 2], 100 * bound_rel.back(),
                ratio[judged / 2], ratio.back(), run.mesh.size(), run.error_estimate.seconds,
                t_radsim);
        }
        std::fflush(stdout);
        csv.flush();
    }
    std::printf(
        "(per point: pass when |error| + 3 sigma <= 2%%, fail when |error| - 3 sigma >= 2%%, sigma "
        "the\n"
        " path-traced reference's relative standard error; 40k samples per point, doubled for "
        "undecided\n"
        " points up to 64x; dim: below 1e-3 of the brightest point, not judged)\n");
    std::printf("wrote %s/sensors.csv and %s/sensor_patches.csv\n", out.c_str(), out.c_str());
    return 0;
}

}  // namespace radsim
