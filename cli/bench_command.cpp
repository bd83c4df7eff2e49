// `radsim bench` (also built as radsim_bench): run time against error, measured.
//
//   radsim bench solvers [--out DIR]   Cornell box at ~1k, 10k, 50k patches:
//       form-factor time and rays, then every solver: time, iterations,
//       residual, and the error of the patch radiosity against the same
//       system solved to 1e-10 (BiCGSTAB), and of the sensors against the
//       finest level.
//   radsim bench views [--out DIR]     Cornell box image RMSE against a long
//       path-traced reference, against time, for the final gather and the
//       path tracer; samples/s and Mrays/s at 1 and 2 threads.
//
//   radsim bench switches [--out DIR]  each "skip what the scene doesn't need"
//       switch on and off (visibility in convex rooms, the accurate direct
//       kernel, row balancing, rows of unlit patches, adaptive refinement):
//       time and sensor error against path-traced references.
//
//   radsim bench effort [--radiance DIR] [--scenes a,b]   bench_effort.cpp
//   radsim bench scaling [--scenes a,b]                   bench_scaling.cpp
//   radsim bench direct [--scenes a,b]                    bench_direct.cpp
//   radsim bench sensors [--scenes a,b]                   bench_sensors.cpp
//
// Tables go to stdout and to DIR/*.csv (default bench-out/).
#include <sys/stat.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "cli/bench_util.h"
#include "cli/commands.h"
#include "cli/pipeline.h"
#include "core/error.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "solvers/effort.h"
#include "solvers/final_gather.h"
#include "solvers/path_tracer.h"

namespace radsim {

namespace {

using namespace bench;

int bench_solvers(const std::string& out) {
    Scene scene = read_scene_file(bundled_scene_path());
    std::ofstream csv(out + "/solvers.csv");
    csv << "patches,max_patch_area,solver,form_factor_s,rays,nonzeros,solve_s,iterations,residual,"
           "radiosity_rel_rms,sensor_rel_rms,sensor_rel_max\n";
    std::printf("%8s %10s %-13s %8s %11s %10s %8s %9s %9s %10s %10s %10s\n", "patches", "area_m2", "solver", "ff_s",
                "rays", "nnz", "solve_s", "iters", "residual", "B_relrms", "E_relrms", "E_relmax");
    // Sensors of the finest level are the reference for the sensor error.
    std::vector<double> areas = {0.003, 0.0003, 0.00006};
    std::vector<std::vector<Rgb>> sensor_by_level;
    std::vector<std::string> rows;
    for (double a : areas) {
        MeshingOptions mo;
        mo.max_patch_area = a;
        PatchMesh mesh = mesh_scene(scene, mo);
        SceneGeometry geo(mesh);
        double t0 = now();
        FormFactors ff = compute_form_factors(geo, FormFactorOptions{});
        double tff = now() - t0;
        SolveOptions ref_opt;
        ref_opt.method = "bicgstab";
        ref_opt.tolerance = 1e-10;
        ref_opt.balance_tolerance = 1e-10;
        RadiositySolution ref = solve_radiosity(mesh, ff, ref_opt);
        SensorOptions so;
        so.gather_rays = 8192;
        auto sens = compute_sensors(geo, scene.sensor_sets, ref.radiosity, so);
        std::vector<Rgb> flat;
        for (auto& set : sens)
            for (auto& r : set) flat.push_back(r.total());
        sensor_by_level.push_back(flat);
        for (const char* m : {"jacobi", "gauss-seidel", "shooting", "bicgstab"}) {
            SolveOptions opt;
            opt.method = m;
            opt.tolerance = 1e-4;
            double t1 = now();
            RadiositySolution sol = solve_radiosity(mesh, ff, opt);
            double ts = now() - t1;
            double err = rel_rms(sol.radiosity, ref.radiosity, &mesh.area);
            char line[512];
            std::snprintf(line, sizeof line, "%zu,%g,%s,%.4f,%zu,%ld,%.4f,%d,%.3e,%.3e", mesh.size(), a, m, tff, ff.rays,
                          long(ff.G.nonZeros()), ts, sol.iterations, sol.residual, err);
            rows.push_back(line);
            std::printf("%8zu %10g %-13s %8.3f %11zu %10ld %8.3f %9d %9.2e %10.2e\n", mesh.size(), a, m, tff, ff.rays,
                        long(ff.G.nonZeros()), ts, sol.iterations, sol.residual, err);
        }
    }
    // Sensor error of each level against the finest.
    for (size_t k = 0; k < rows.size(); ++k) {
        const auto& s = sensor_by_level[k / 4];
        const auto& ref = sensor_by_level.back();
        const double mx = rel_max(s, ref);
        csv << rows[k] << "," << rel_rms(s, ref) << "," << mx << "\n";
        if (k % 4 == 0)
            std::printf("level %zu: sensor error against the finest level: rel RMS %.3e, rel max %.3e\n", k / 4,
                        rel_rms(s, ref), mx);
    }
    std::printf("wrote %s/solvers.csv\n", out.c_str());
    return 0;
}

double image_rel_rmse(const Image& a, const Image& ref) {
    double num = 0, den = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        double d = luminance_y(a.pixels[i]) - luminance_y(ref.pixels[i]);
        num += d * d;
        den += luminance_y(ref.pixels[i]) * luminance_y(ref.pixels[i]);
    }
    return std::sqrt(num / den);
}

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
    std::printf("reference: path tracer, %dx%d, %d spp, %.1f s; radiosity solution %.2f s (%zu patches)\n", cam.width,
                cam.height, ref_opt.spp, now() - tr, t_solve, run.mesh.size());
    std::ofstream csv(out + "/views.csv");
    csv << "method,spp,threads,seconds,samples_per_s,mrays_per_s,rel_rmse\n";
    std::printf("%-8s %6s %7s %9s %12s %10s %10s\n", "method", "spp", "threads", "seconds", "samples/s", "Mrays/s",
                "rel_rmse");
    for (int threads : {1, 2}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
        for (const char* method : {"gather", "path"}) {
            for (int spp : {1, 4, 16, 64, 256}) {
                if (threads == 1 && spp > 64) continue;
                RenderOptions o;
                o.spp = spp;
                o.seed = 7;
                RenderStats st;
                Image img = std::string(method) == "path" ? render_path(*run.geometry, cam, o, &st)
                                                          : render_gather(*run.geometry, cam, run.solution.radiosity, o, true, &st);
                double e = image_rel_rmse(img, ref);
                std::printf("%-8s %6d %7d %9.3f %12.4g %10.3f %10.4f\n", method, spp, threads, st.seconds,
                            st.samples / st.seconds, st.rays / st.seconds / 1e6, e);
                csv << method << "," << spp << "," << threads << "," << st.seconds << "," << st.samples / st.seconds
                    << "," << st.rays / st.seconds / 1e6 << "," << e << "\n";
            }
        }
    }
    std::printf("(gather times exclude the radiosity solution, %.2f s, which is computed once per scene)\n", t_solve);
    std::printf("wrote %s/views.csv\n", out.c_str());
    return 0;
}

int bench_switches(const std::string& out, const std::vector<std::string>& scenes, double tolerance) {
    std::ofstream csv(out + "/switches.csv");
    csv << "scene,switch,state,patches,seconds,rays,sensor_rel_rms,radiosity_noise\n";
    std::printf("%-12s %-18s %-4s %8s %9s %11s %10s %9s\n", "scene", "switch", "on", "patches", "seconds", "rays", "E_relrms",
                "B_noise");
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    for (const std::string& scene_name : scenes) {
        const char* name = scene_name.c_str();
        Scene scene = read_scene_file(data + "/" + scene_name + "/scene.json");
        if (tolerance > 0) scene.settings.tolerance = tolerance;
        MeshingOptions mo;
        mo.max_patch_area = scene.settings.max_patch_area;
        PatchMesh mesh = mesh_scene(scene, mo);
        SceneGeometry geo(mesh);
        std::vector<Rgb> ref = reference_sensors(geo, scene, 20000);
        struct Case { const char* name; bool on; };
        for (Case c : {Case{"baseline", true}, Case{"skip_visibility", false}, Case{"shaft_culling", false},
                       Case{"accurate_direct", false}, Case{"near_pairs", true},
                       Case{"balance_rows", false}, Case{"skip_unlit", false}, Case{"refine", true}}) {
            RunOptions ro;
            ro.settings = scene.settings;
            if (std::string(c.name) == "refine") ro.settings.refine_passes = 1;
            double t0 = now();
            RunResult r;
            // The switches live in FormFactorOptions; run the stages by hand for them.
            FormFactorOptions fo;
            fo.seed = ro.settings.seed;
            fo.rays_per_patch = effort_rays_per_patch(ro.settings.tolerance, mesh.size());
            if (std::string(c.name) == "skip_visibility") fo.skip_visibility_if_convex = false;
            if (std::string(c.name) == "shaft_culling") fo.shaft_culling = false;
            if (std::string(c.name) == "accurate_direct") fo.accurate_direct = false;
            if (std::string(c.name) == "near_pairs") fo.near_pairs = true;
            if (std::string(c.name) == "balance_rows") fo.balance = false;
            if (std::string(c.name) == "skip_unlit") fo.skip_unlit = false;
            std::vector<Rgb> sensors;
            size_t rays = 0, patches = 0;
            double noise = -1;
            if (std::string(c.name) == "refine") {
                run_pipeline(scene, ro, r);
                sensors = flatten(r.sensors);
                rays = r.rays;
                patches = r.mesh.size();
            } else {
                FormFactors ff = compute_form_factors(geo, fo);
                SolveOptions so;
                so.method = ro.settings.solver;
                so.tolerance = ro.settings.tolerance;
                RadiositySolution sol = solve_radiosity(mesh, ff, so);
                SensorOptions sopt;
                effort_sensor_gather(ro.settings.tolerance, sopt);
                sopt.shaft_culling = fo.shaft_culling;
                sensors = flatten(compute_sensors(geo, scene.sensor_sets, sol.radiosity, sopt, &rays));
                rays += ff.rays;
                patches = mesh.size();
                // The patch radiosity's own Monte Carlo noise: a second run with
                // another seed, rel. RMS of the difference (area-weighted) / sqrt 2.
                double t1 = now();
                FormFactorOptions fo2 = fo;
                fo2.seed = fo.seed + 1000;
                RadiositySolution sol2 = solve_radiosity(mesh, compute_form_factors(geo, fo2), so);
                std::vector<Rgb> r1(mesh.size()), r2(mesh.size());  // reflected parts: B - E
                for (size_t i = 0; i < mesh.size(); ++i) {
                    r1[i] = sol.radiosity[i] - mesh.exitance[i];
                    r2[i] = sol2.radiosity[i] - mesh.exitance[i];
                }
                noise = rel_rms(r2, r1, &mesh.area) / std::sqrt(2.0);
                t0 += now() - t1;  // not part of the run's time
            }
            double t = now() - t0;
            double e = rel_rms(sensors, ref);
            std::printf("%-12s %-18s %-4s %8zu %9.3f %11zu %10.4f %9s\n", name, c.name,
                        std::string(c.name) == "baseline" ? "-" : (c.on ? "on" : "off"), patches, t, rays, e,
                        noise < 0 ? "-" : std::to_string(noise).substr(0, 7).c_str());
            csv << name << "," << c.name << "," << (c.on ? "on" : "off") << "," << patches << "," << t << "," << rays
                << "," << e << "," << (noise < 0 ? std::string() : std::to_string(noise)) << "\n";
        }
    }
    std::printf("(sensor error against path tracing with 20000 samples per point, itself about 1%% noisy in dim corners;\n"
                " B_noise: reflected patch radiosity's rel. RMS difference between two seeds / sqrt 2, area-weighted)\n");
    std::printf("wrote %s/switches.csv\n", out.c_str());
    return 0;
}

}  // namespace

int bench_effort(const std::string& out, const std::string& radiance_dir, const std::vector<std::string>& scenes);
int bench_scaling(const std::string& out, const std::vector<std::string>& scenes);
int bench_direct(const std::string& out, const std::vector<std::string>& scenes);
int bench_sensors(const std::string& out, const std::vector<std::string>& scenes);

int run_bench(const BenchOptions& b) {
    // Every named scene is read before any benchmark starts, so that a typo
    // fails at once (exit 2, one line) instead of after minutes of work.
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    for (const std::string& name : b.scenes) {
        struct stat st {};
        if (::stat((data + "/" + name + "/scene.json").c_str(), &st) != 0)
            throw InputError("radsim bench: --scenes: '" + name + "' is not a bundled scene (a folder of " + data + ")");
        (void)read_scene_file(data + "/" + name + "/scene.json");
    }
    ::mkdir(b.out.c_str(), 0777);
    const std::string& what = b.what;
    std::vector<std::string> effort_scenes = b.scenes;
    if (effort_scenes.empty()) effort_scenes = {"furnace", "cornell-box", "office", "two-rooms", "fzk-haus"};
    std::vector<std::string> scaling_scenes = b.scenes;
    if (scaling_scenes.empty()) scaling_scenes = {"office", "fzk-haus"};
    if (what == "solvers") return bench_solvers(b.out);
    if (what == "views") return bench_views(b.out);
    std::vector<std::string> switch_scenes = b.scenes;
    if (switch_scenes.empty())
        switch_scenes = {"furnace", "luminous-ceiling", "cornell-box", "office", "two-rooms", "fzk-haus"};
    if (what == "switches") return bench_switches(b.out, switch_scenes, b.tolerance);
    if (what == "effort") return bench_effort(b.out, b.radiance, effort_scenes);
    if (what == "scaling") return bench_scaling(b.out, scaling_scenes);
    std::vector<std::string> direct_scenes = b.scenes;
    if (direct_scenes.empty()) direct_scenes = {"cornell-box", "office", "two-rooms", "luminous-ceiling", "fzk-haus"};
    if (what == "direct") return bench_direct(b.out, direct_scenes);
    std::vector<std::string> sensor_scenes = b.scenes;
    if (sensor_scenes.empty()) sensor_scenes = {"cornell-box", "office", "two-rooms", "fzk-haus"};
    if (what == "sensors") return bench_sensors(b.out, sensor_scenes);
    if (what == "all")
        return bench_solvers(b.out) | bench_views(b.out) | bench_switches(b.out, switch_scenes, b.tolerance) |
               bench_effort(b.out, b.radiance, effort_scenes) | bench_scaling(b.out, scaling_scenes) |
               bench_direct(b.out, direct_scenes) | bench_sensors(b.out, sensor_scenes);
    std::fprintf(stderr,
                 "radsim bench: '%s' is not a benchmark (solvers, views, switches, effort, scaling, direct, sensors, "
                 "all)\n",
                 what.c_str());
    return 2;
}

}  // namespace radsim
