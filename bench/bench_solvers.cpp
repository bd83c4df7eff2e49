// radsim bench solvers: the Cornell box at ~1k, 10k and 50k patches:
// form-factor time and rays, then every solver: time, iterations, residual,
// and the error of the patch radiosity against the same system solved to
// 1e-10 (BiCGSTAB), and of the sensors against the finest level.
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

int bench_solvers(const std::string& out) {
    Scene scene = read_scene_file(bundled_scene_path());
    std::ofstream csv(out + "/solvers.csv");
    csv << "patches,max_patch_area,solver,form_factor_s,rays,nonzeros,solve_s,iterations,residual,"
           "radiosity_rel_rms,sensor_rel_rms,sensor_rel_max\n";
    std::printf("%8s %10s %-13s %8s %11s %10s %8s %9s %9s %10s %10s %10s\n", "patches", "area_m2",
                "solver", "ff_s", "rays", "nnz", "solve_s", "iters", "residual", "B_relrms",
                "E_relrms", "E_relmax");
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
        ref_opt.method = SolverMethod::BiCGSTAB;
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
        for (SolverMethod method : kSolverMethods) {
            const char* m = solver_name(method);
            SolveOptions opt;
            opt.method = method;
            opt.tolerance = 1e-4;
            double t1 = now();
            RadiositySolution sol = solve_radiosity(mesh, ff, opt);
            double ts = now() - t1;
            double err = rel_rms(sol.radiosity, ref.radiosity, &mesh.area);
            char line[512];
            std::snprintf(line, sizeof line, "%zu,%g,%s,%.4f,%zu,%ld,%.4f,%d,%.3e,%.3e",
                          mesh.size(), a, m, tff, ff.rays, long(ff.G.nonZeros()), ts,
                          sol.iterations, sol.residual, err);
            rows.push_back(line);
            std::printf("%8zu %10g %-13s %8.3f %11zu %10ld %8.3f %9d %9.2e %10.2e\n", mesh.size(),
                        a, m, tff, ff.rays, long(ff.G.nonZeros()), ts, sol.iterations, sol.residual,
                        err);
        }
    }
    // Sensor error of each level against the finest.
    for (size_t k = 0; k < rows.size(); ++k) {
        const auto& s = sensor_by_level[k / 4];
        const auto& ref = sensor_by_level.back();
        const double mx = rel_max(s, ref);
        csv << rows[k] << "," << rel_rms(s, ref) << "," << mx << "\n";
        if (k % 4 == 0)
            std::printf(
                "level %zu: sensor error against the finest level: rel RMS %.3e, rel max %.3e\n",
                k / 4, rel_rms(s, ref), mx);
    }
    std::printf("wrote %s/solvers.csv\n", out.c_str());
    return 0;
}

}  // namespace radsim
