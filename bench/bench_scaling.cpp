// `radsim bench scaling`: how time and memory grow with the patch count, from
// about 1k to 200k patches, on the office and the FZK-Haus (whose ~4,600
// planar regions and 21,668 input triangles put its coarsest mesh near 25k
// patches and make its count grow slower than 1/area: the area is corrected
// by meshing alone until the count is near its target). Each size is a full
// `radsim solve` pipeline at default settings but the patch size; the cost
// exponents are least-squares slopes on log-log axes. Table:
// OUT/scaling.csv; chart: OUT/scaling.png.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "bench/bench.h"
#include "bench/bench_util.h"
#include "core/scene_reader.h"
#include "pipeline/bundled_data.h"
#include "pipeline/pipeline.h"
#include "viewer/chart.h"

namespace radsim {

int bench_scaling(const std::string& out, const std::vector<std::string>& scenes) {
    using namespace bench;
    std::ofstream csv(out + "/scaling.csv");
    csv << "scene,max_patch_area,patches,mesh_s,form_factor_s,solve_s,sensors_s,total_s,rays,"
           "nonzeros,memory_mb\n";
    std::printf("%-10s %10s %8s %8s %8s %8s %8s %9s %12s %11s %8s\n", "scene", "area_m2", "patches",
                "mesh_s", "ff_s", "solve_s", "sens_s", "total_s", "rays", "nnz", "mem_MB");
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    ChartSpec time_chart{"time and memory against patch count", "patches", "seconds / GB", {}};
    for (const std::string& name : scenes) {
        Scene scene = read_scene_file(bench_scene_file(data, name));
        // Patch counts scale as 1/area; probe the default size, then aim at the targets.
        MeshingOptions mo;
        mo.max_patch_area = scene.settings.max_patch_area;
        const double n0 = double(mesh_scene(scene, mo).size());
        std::vector<double> patches, total, ff_time, memory;
        size_t last = 0;
        for (double target : {1e3, 3e3, 1e4, 3e4, 1e5, 2e5}) {
            Settings st = scene.settings;
            st.max_patch_area = scene.settings.max_patch_area * n0 / target;
            // A building's many small regions keep the count from following 1/area
            // (the FZK-Haus gave 100k patches where 200k were aimed at): correct
            // the area by meshing alone (under a second) until the count is near.
            for (int step = 0; step < 4 && target > n0; ++step) {
                MeshingOptions probe;
                probe.max_patch_area = st.max_patch_area;
                const double got = double(mesh_scene(scene, probe).size());
                if (got > 0.85 * target) break;
                st.max_patch_area *= std::max(got / target, 0.25);
            }
            RunOptions ro;
            ro.settings = st;
            ro.memory_limit = 16e9;
            const double rss0 = reset_peak_memory();
            double t0 = now();
            RunResult r;
            run_pipeline(scene, ro, r);
            double t = now() - t0;
            if (r.mesh.size() < 1.3 * double(last)) continue;  // below the scene's coarsest mesh
            last = r.mesh.size();
            double mem = peak_memory_bytes() - rss0;
            auto stage = [&](const char* s) {
                for (auto& [k, v] : r.timings)
                    if (k == s) return v;
                return 0.0;
            };
            std::printf("%-10s %10.4g %8zu %8.2f %8.2f %8.2f %8.2f %9.2f %12zu %11ld %8.0f\n",
                        name.c_str(), st.max_patch_area, r.mesh.size(), stage("mesh"),
                        stage("form_factors"), stage("solve"), stage("sensors"), t, r.rays,
                        long(r.ff.G.nonZeros()), mem / 1e6);
            std::fflush(stdout);
            csv << name << "," << st.max_patch_area << "," << r.mesh.size() << "," << stage("mesh")
                << "," << stage("form_factors") << "," << stage("solve") << "," << stage("sensors")
                << "," << t << "," << r.rays << "," << r.ff.G.nonZeros() << "," << mem / 1e6
                << "\n";
            patches.push_back(double(r.mesh.size()));
            total.push_back(t);
            ff_time.push_back(stage("form_factors"));
            memory.push_back(mem / 1e9);
        }
        std::printf(
            "%s: %.0f to %.0f patches: time ~ n^%.2f (form factors n^%.2f), peak memory ~ n^%.2f\n",
            name.c_str(), patches.front(), patches.back(), loglog_slope(patches, total),
            loglog_slope(patches, ff_time), loglog_slope(patches, memory));
        time_chart.series.push_back({name + " time (s)", patches, total});
        time_chart.series.push_back({name + " peak memory (GB)", patches, memory});
    }
    std::string why = write_loglog_chart(out + "/scaling.png", time_chart);
    std::printf(why.empty() ? "wrote %s/scaling.png\n" : "no chart %s/scaling.png: %s\n",
                out.c_str(), why.c_str());
    std::printf("wrote %s/scaling.csv\n", out.c_str());
    return 0;
}

}  // namespace radsim
