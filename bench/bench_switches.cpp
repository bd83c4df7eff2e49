// radsim bench switches: each "skip what the scene doesn't need" switch on
// and off (visibility in convex rooms, the accurate direct kernel, row
// balancing, rows of unlit patches, adaptive refinement): time and sensor
// error against path-traced references.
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

int bench_switches(const std::string& out, const std::vector<std::string>& scenes,
                   double tolerance) {
    std::ofstream csv(out + "/switches.csv");
    csv << "scene,switch,state,patches,seconds,rays,sensor_rel_rms,radiosity_noise\n";
    std::printf("%-12s %-18s %-4s %8s %9s %11s %10s %9s\n", "scene", "switch", "on", "patches",
                "seconds", "rays", "E_relrms", "B_noise");
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    for (const std::string& scene_name : scenes) {
        const char* name = scene_name.c_str();
        Scene scene = read_scene_file(bench_scene_file(data, scene_name));
        if (tolerance > 0) scene.settings.tolerance = tolerance;
        MeshingOptions mo;
        mo.max_patch_area = scene.settings.max_patch_area;
        PatchMesh mesh = mesh_scene(scene, mo);
        SceneGeometry geo(mesh);
        std::vector<Rgb> ref = reference_sensors(geo, scene, 20000);
        struct Case {
            const char* name;
            bool on;
        };
        for (Case c :
             {Case{"baseline", true}, Case{"skip_visibility", false}, Case{"shaft_culling", false},
              Case{"accurate_direct", false}, Case{"near_pairs", true}, Case{"balance_rows", false},
              Case{"skip_unlit", false}, Case{"refine", true}}) {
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
                sensors =
                    flatten(compute_sensors(geo, scene.sensor_sets, sol.radiosity, sopt, &rays));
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
                        std::string(c.name) == "baseline" ? "-" : (c.on ? "on" : "off"), patches, t,
                        rays, e, noise < 0 ? "-" : std::to_string(noise).substr(0, 7).c_str());
            csv << name << "," << c.name << "," << (c.on ? "on" : "off") << "," << patches << ","
                << t << "," << rays << "," << e << ","
                << (noise < 0 ? std::string() : std::to_string(noise)) << "\n";
        }
    }
    std::printf(
        "(sensor error against path tracing with 20000 samples per point, itself about 1%% noisy "
        "in dim corners;\n"
        " B_noise: reflected patch radiosity's rel. RMS difference between two seeds / sqrt 2, "
        "area-weighted)\n");
    std::printf("wrote %s/switches.csv\n", out.c_str());
    return 0;
}

}  // namespace radsim
