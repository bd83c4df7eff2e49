// radsim bench views: image error against time for every view method (the
// final gather of the radiosity solution, path tracing, light tracing,
// bidirectional path tracing and photon mapping), on the Cornell box (a large ceiling light
// that next-event estimation sees from almost everywhere) and the office
// (a small uplight whose light reaches the camera mostly after a bounce off
// the ceiling: where paths from the light should win). The error is the
// image's relative RMS error in luminance against a long path-traced
// reference, with the reference's own noise taken out (its per-pixel
// variance estimate subtracted from the squared error), and at equal time
// as rmse * sqrt(seconds) (Monte Carlo error falls as 1/sqrt(time): the
// smaller, the more efficient). Each image is rendered as `radsim render`
// renders it, in two halves, and its noise estimate (p95_est, progressive.h)
// stands beside the same statistic of its true error (p95_err) and the RMS
// error its per-sample variances would predict (var_est).
#include <sys/stat.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "bench/bench.h"
#include "bench/bench_util.h"
#include "core/error.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "pipeline/bundled_data.h"
#include "pipeline/effort.h"
#include "pipeline/pipeline.h"
#include "solvers/views/bidirectional.h"
#include "solvers/views/final_gather.h"
#include "solvers/views/light_tracer.h"
#include "solvers/views/path_tracer.h"
#include "solvers/views/photon_mapper.h"
#include "solvers/views/progressive.h"

namespace radsim {

using namespace bench;

namespace {

// Relative RMS error of the image's luminance against `ref`, less the
// reference's own noise: `ref_noise2`, its squared error summed over the
// pixels, from two independent halves A and B as sum (A - B)² / 4 (right
// whatever the sampling pattern; a per-sample variance would overstate the
// noise of stratified pixel samples).
double image_rel_rmse(const Image& a, const Image& ref, double ref_noise2) {
    double num = 0, den = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        const double d = luminance_y(a.pixels[i]) - luminance_y(ref.pixels[i]);
        num += d * d;
        den += luminance_y(ref.pixels[i]) * luminance_y(ref.pixels[i]);
    }
    return std::sqrt(std::max(num - ref_noise2, 0.0) / den);
}

// The estimator's own noise estimate: its per-pixel variances over spp,
// relative to the reference, as the RMS error above.
double own_rel_noise(const Image& var, int spp, const Image& ref) {
    double num = 0, den = 0;
    for (size_t i = 0; i < var.pixels.size(); ++i) {
        num += luminance_y(var.pixels[i]) / spp;
        den += luminance_y(ref.pixels[i]) * luminance_y(ref.pixels[i]);
    }
    return std::sqrt(num / den);
}

}  // namespace

int bench_views(const std::string& out) {
    std::ofstream csv(out + "/views.csv");
    csv << "scene,method,spp,threads,seconds,samples_per_s,mrays_per_s,rel_rmse,variance_estimate,"
           "p95_error,p95_estimate,rmse_sqrt_s\n";
    for (const std::string name : {"cornell-box", "office"}) {
        const std::string path = name == "cornell-box" ? bundled_scene_path()
                                                       : bundled_data_dir() + "/office/scene.json";
        Scene scene = read_scene_file(path);
        Camera cam = scene.cameras[0];
        const double aspect = double(cam.width) / cam.height;
        cam.height = name == "cornell-box" ? 96 : 72;
        cam.width = int(std::lround(cam.height * aspect));
        RunOptions ro;
        ro.settings = scene.settings;
        ro.compute_sensors = false;
        const double t0 = now();
        RunResult run;
        run_pipeline(scene, ro, run);
        const double t_solve = now() - t0;
        RenderOptions ref_opt;
        ref_opt.spp = name == "cornell-box" ? 4096 : 8192;
        ref_opt.luminaires = run.point_lights.get();
        const double tr = now();
        // Two independent halves: their mean is the reference, their
        // difference its noise.
        ref_opt.spp /= 2;
        ref_opt.seed = 99;
        const Image half_a = render_path(*run.geometry, cam, ref_opt);
        ref_opt.seed = 100;
        const Image half_b = render_path(*run.geometry, cam, ref_opt);
        Image ref = half_a;
        double ref_noise2 = 0, ref_den = 0;
        for (size_t i = 0; i < ref.pixels.size(); ++i) {
            ref.pixels[i] = (half_a.pixels[i] + half_b.pixels[i]) * 0.5;
            const double d = luminance_y(half_a.pixels[i]) - luminance_y(half_b.pixels[i]);
            ref_noise2 += d * d / 4;
            ref_den += luminance_y(ref.pixels[i]) * luminance_y(ref.pixels[i]);
        }
        std::printf(
            "%s: reference path tracer %dx%d, %d spp, %.1f s, its own error %.2g; radiosity "
            "solution %.2f s (%zu patches)\n",
            name.c_str(), cam.width, cam.height, 2 * ref_opt.spp, now() - tr,
            std::sqrt(ref_noise2 / ref_den), t_solve, run.mesh.size());
        std::printf("%-8s %6s %7s %9s %12s %10s %10s %10s %10s %10s %12s\n", "method", "spp",
                    "threads", "seconds", "samples/s", "Mrays/s", "rel_rmse", "var_est", "p95_err",
                    "p95_est", "rmse*sqrt(s)");
        for (int threads : {1, 2}) {
            if (threads == 1 && name != "cornell-box") continue;  // rates on one scene
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
            // The photon map at the default size, traced once per thread count
            // (its time counts in every photon row).
            RenderOptions mo;
            mo.luminaires = run.point_lights.get();
            mo.seed = 7;
            const PhotonMapper photons(*run.geometry, mo);
            for (const std::string method : {"gather", "path", "light", "bdpt", "photon"}) {
                for (int spp : {4, 16, 64, 256}) {
                    if (threads == 1 && spp > 64) continue;
                    RenderOptions o;
                    o.spp = spp;
                    o.seed = 7;
                    o.luminaires = run.point_lights.get();
                    RenderStats st;
                    Image var;
                    const RenderPass pass = [&](const RenderOptions& po, RenderStats* ps,
                                                Image* pv) {
                        if (method == "path") return render_path(*run.geometry, cam, po, ps, pv);
                        if (method == "light") return render_light(*run.geometry, cam, po, ps, pv);
                        if (method == "bdpt")
                            return render_bidirectional(*run.geometry, cam, po, ps, pv);
                        if (method == "photon") return photons.render(cam, po, ps, pv);
                        return render_gather(*run.geometry, cam, run.solution.radiosity, po, true,
                                             ps, pv);
                    };
                    // As `radsim render` renders: two halves, with the noise estimate.
                    ProgressiveResult pr;
                    Image img = render_progressive(pass, o, HUGE_VAL, spp, &st, &var, &pr);
                    if (method == "photon") st.seconds += photons.stats().seconds;
                    const double e = image_rel_rmse(img, ref, ref_noise2);
                    const double own = own_rel_noise(var, spp, ref);
                    const double p95 = relative_error_p95(img, ref);
                    const double eff = e * std::sqrt(st.seconds);
                    std::printf(
                        "%-8s %6d %7d %9.3f %12.4g %10.3f %10.4f %10.4f %10.4f %10.4f %12.4f\n",
                        method.c_str(), spp, threads, st.seconds, st.samples / st.seconds,
                        st.rays / st.seconds / 1e6, e, own, p95, pr.noise, eff);
                    csv << name << "," << method << "," << spp << "," << threads << ","
                        << st.seconds << "," << st.samples / st.seconds << ","
                        << st.rays / st.seconds / 1e6 << "," << e << "," << own << "," << p95 << ","
                        << pr.noise << "," << eff << "\n";
                }
            }
        }
        std::printf(
            "(gather times exclude the radiosity solution, %.2f s, computed once per "
            "scene)\n\n",
            t_solve);
    }
    std::printf("wrote %s/views.csv\n", out.c_str());
    return 0;
}

}  // namespace radsim
