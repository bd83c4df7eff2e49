// radsim bench views: Cornell box image RMSE against a long path-traced
// reference, against time, for the final gather and the path tracer;
// samples/s and Mrays/s at 1 and 2 threads.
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
#include "solvers/views/final_gather.h"
#include "solvers/views/path_tracer.h"

namespace radsim {

using namespace bench;

namespace {

double image_rel_rmse(const Image& a, const Image& ref) {
    double num = 0, den = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        double d = luminance_y(a.pixels[i]) - luminance_y(ref.pixels[i]);
        num += d * d;
        den += luminance_y(ref.pixels[i]) * luminance_y(ref.pixels[i]);
    }
    return std::sqrt(num / den);
}

}  // namespace

int bench_views(const std::string& out) {
    Scene scene = read_scene_file(bundled_scene_path());
    Camera cam = scene.cameras[0];
    cam.width = cam.height = 96;
    RunOptions ro;
    ro.settings = scene.settings;
    ro.compute_sensors = false;
    double t0 = now();
    RunResult run;
    run_pipeline(scene, ro, run);
    double t_solve = now() - t0;
    RenderOptions ref_opt;
    ref_opt.spp = 4096;
    ref_opt.seed = 99;
    double tr = now();
    Image ref = render_path(*run.geometry, cam, ref_opt);
    std::printf(
        "reference: path tracer, %dx%d, %d spp, %.1f s; radiosity solution %.2f s (%zu patches)\n",
        cam.width, cam.height, ref_opt.spp, now() - tr, t_solve, run.mesh.size());
    std::ofstream csv(out + "/views.csv");
    csv << "method,spp,threads,seconds,samples_per_s,mrays_per_s,rel_rmse\n";
    std::printf("%-8s %6s %7s %9s %12s %10s %10s\n", "method", "spp", "threads", "seconds",
                "samples/s", "Mrays/s", "rel_rmse");
    for (int threads : {1, 2}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
        for (const char* method : {"gather", "path"}) {
            for (int spp : {1, 4, 16, 64, 256}) {
                if (threads == 1 && spp > 64) continue;
                RenderOptions o;
                o.spp = spp;
                o.seed = 7;
                RenderStats st;
                Image img =
                    std::string(method) == "path"
                        ? render_path(*run.geometry, cam, o, &st)
                        : render_gather(*run.geometry, cam, run.solution.radiosity, o, true, &st);
                double e = image_rel_rmse(img, ref);
                std::printf("%-8s %6d %7d %9.3f %12.4g %10.3f %10.4f\n", method, spp, threads,
                            st.seconds, st.samples / st.seconds, st.rays / st.seconds / 1e6, e);
                csv << method << "," << spp << "," << threads << "," << st.seconds << ","
                    << st.samples / st.seconds << "," << st.rays / st.seconds / 1e6 << "," << e
                    << "\n";
            }
        }
    }
    std::printf(
        "(gather times exclude the radiosity solution, %.2f s, which is computed once per scene)\n",
        t_solve);
    std::printf("wrote %s/views.csv\n", out.c_str());
    return 0;
}

}  // namespace radsim
