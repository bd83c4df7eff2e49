// radsim bench hemicube: the hemicube (Cohen & Greenberg 1985;
// solvers/radiosity/hemicube.h) against radsim's ray-cast form factors
// (form_factors.h), error against time. Per scene, on one mesh: a reference
// matrix of 32,768 ray-cast rays per patch, solved; then each estimator's
// matrix (the ray-cast one at 64 to 4096 rays per patch, the hemicube at 8 to
// 128 pixels across its top face) built, timed and solved alike, and its
// patches' reflected radiosity B - E compared with the reference's:
// area-weighted relative RMS over the patches. The hemicube's rows are
// point-to-area factors from the patches' centres, made symmetric as
// G_ij = (A_i F_ij + A_j F_ji) / 2 (the ray-cast matrix is symmetric too).
// Table: OUT/hemicube.csv.
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "bench/bench.h"
#include "bench/bench_util.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "meshing/mesher.h"
#include "pipeline/bundled_data.h"
#include "solvers/radiosity/hemicube.h"
#include "solvers/radiosity/radiosity_solver.h"

namespace radsim {

using namespace bench;

namespace {

FormFactors hemicube_matrix(const SceneGeometry& geo, int resolution, size_t& rays) {
    const PatchMesh& m = geo.mesh();
    const size_t n = m.size();
    std::vector<HemicubeRow> rows(n);
    tbb::parallel_for(size_t(0), n,
                      [&](size_t i) { rows[i] = hemicube_row(geo, int(i), resolution); });
    FormFactors ff;
    ff.escape.resize(n);
    ff.back.resize(n);
    ff.row_sum.resize(n);
    std::vector<Eigen::Triplet<float, int>> t;
    rays = 0;
    for (size_t i = 0; i < n; ++i) {
        rays += rows[i].rays;
        ff.escape[i] = rows[i].missed;
        ff.back[i] = rows[i].back;
        for (const auto& [j, f] : rows[i].factors) {
            ff.row_sum[i] += f;
            const float g = float(0.5 * m.area[i] * f);
            t.push_back({int(i), j, g});
            t.push_back({j, int(i), g});
        }
    }
    ff.G.resize(Eigen::Index(n), Eigen::Index(n));
    ff.G.setFromTriplets(t.begin(), t.end());
    ff.rays = rays;
    return ff;
}

// Area-weighted relative RMS of the reflected radiosity against the reference's.
double reflected_error(const PatchMesh& m, const std::vector<Rgb>& b, const std::vector<Rgb>& ref) {
    double num = 0, den = 0;
    for (size_t i = 0; i < m.size(); ++i) {
        const double e = luminance_y(b[i] - m.exitance[i]), r = luminance_y(ref[i] - m.exitance[i]);
        num += m.area[i] * (e - r) * (e - r);
        den += m.area[i] * r * r;
    }
    return den > 0 ? std::sqrt(num / den) : 0;
}

}  // namespace

int bench_hemicube(const std::string& out, const std::vector<std::string>& scenes) {
    std::ofstream csv(out + "/hemicube.csv");
    csv << "scene,patches,estimator,setting,seconds,rays,reflected_rel_rms\n";
    std::printf("%-12s %8s %-10s %8s %9s %12s %12s\n", "scene", "patches", "estimator", "setting",
                "seconds", "rays", "B-E rel rms");
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    for (const std::string& name : scenes) {
        const Scene scene = read_scene_file(bench_scene_file(data, name));
        MeshingOptions mo;
        // About a thousand patches: the reference's 32k rays each stay affordable.
        mo.max_patch_area = scene.total_area() / 600;
        const PatchMesh mesh = mesh_scene(scene, mo);
        const SceneGeometry geo(mesh);
        SolveOptions so;
        so.tolerance = 1e-8;
        FormFactorOptions ro;
        ro.rays_per_patch = 32768;
        const std::vector<Rgb> ref =
            solve_radiosity(mesh, compute_form_factors(geo, ro), so).radiosity;
        auto row = [&](const char* estimator, int setting, double seconds, size_t rays,
                       const FormFactors& ff) {
            const double e = reflected_error(mesh, solve_radiosity(mesh, ff, so).radiosity, ref);
            std::printf("%-12s %8zu %-10s %8d %9.3f %12zu %11.3f%%\n", name.c_str(), mesh.size(),
                        estimator, setting, seconds, rays, 100 * e);
            csv << name << "," << mesh.size() << "," << estimator << "," << setting << ","
                << seconds << "," << rays << "," << e << "\n";
        };
        for (int rays : {64, 256, 1024, 4096}) {
            FormFactorOptions fo;
            fo.rays_per_patch = rays;
            fo.seed = 7;
            const double t0 = now();
            FormFactors ff = compute_form_factors(geo, fo);
            row("ray-cast", rays, now() - t0, ff.rays, ff);
        }
        for (int r : {8, 16, 32, 64, 128}) {
            size_t rays = 0;
            const double t0 = now();
            FormFactors ff = hemicube_matrix(geo, r, rays);
            row("hemicube", r, now() - t0, rays, ff);
        }
        std::fflush(stdout);
    }
    std::printf(
        "(setting: rays per patch, or the hemicube's pixels across its top face; error of "
        "the patches' reflected radiosity against 32,768 ray-cast rays per patch)\n"
        "wrote %s/hemicube.csv\n",
        out.c_str());
    return 0;
}

}  // namespace radsim
