#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.h"
#include "cli/html_report.h"
#include "cli/pipeline.h"
#include "cli/progress_display.h"
#include "core/error.h"
#include "core/output_file.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "viewer/vtk_output.h"

#ifndef RADSIM_DATA_DIR
#define RADSIM_DATA_DIR "data"
#endif

namespace radsim {

namespace {

}  // namespace

void make_output_dir(const std::string& dir) {
    std::string cur;
    std::stringstream ss(dir);
    std::string part;
    if (!dir.empty() && dir[0] == '/') cur = "/";
    while (std::getline(ss, part, '/')) {
        if (part.empty()) continue;
        cur += part + "/";
        if (::mkdir(cur.c_str(), 0777) != 0 && errno != EEXIST)
            throw InputError(dir + ": cannot create the output directory (" + std::strerror(errno) + ")");
    }
    struct stat st;
    if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        throw InputError(dir + ": is not a directory");
}

namespace {

// Figures EN 12464-1 asks of a work plane: Emin, Eavg, Emax and U0 = Emin/Eavg.
nlohmann::json sensor_summary(const SensorSet& set, const std::vector<SensorReading>& r) {
    double mn = HUGE_VAL, mx = 0, sum = 0;
    for (auto& x : r) {
        double l = to_photometric(x.total());
        mn = std::min(mn, l);
        mx = std::max(mx, l);
        sum += l;
    }
    double avg = r.empty() ? 0 : sum / double(r.size());
    return {{"name", set.name}, {"points", r.size()}, {"lux_min", r.empty() ? 0 : mn}, {"lux_avg", avg},
            {"lux_max", mx}, {"uniformity_U0", avg > 0 ? mn / avg : 0}};
}

std::string csv_number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

}  // namespace

std::string bundled_scene_path() {
    const char* env = std::getenv("RADSIM_DATA_DIR");
    std::string dir = env && *env ? env : RADSIM_DATA_DIR;
    return dir + "/cornell-box/scene.json";
}

Scene load_scene(const CommonOptions& o) {
    std::string path = o.scene.empty() ? bundled_scene_path() : o.scene;
    Scene s = read_scene_file(path);
    Settings& st = s.settings;
    if (!o.solver.empty()) st.solver = o.solver;
    if (o.tolerance > 0) st.tolerance = o.tolerance;
    if (o.max_patch_area > 0) st.max_patch_area = o.max_patch_area;
    if (o.seed >= 0) st.seed = uint64_t(o.seed);
    if (o.threads >= 0) st.threads = o.threads;
    if (o.rays_per_patch > 0) st.rays_per_patch = o.rays_per_patch;
    if (o.sensor_rays > 0) st.sensor_rays = o.sensor_rays;
    if (o.refine >= 0) st.refine_passes = o.refine;
    if (o.matrix_free) st.matrix_free = true;
    if (!is_solver_name(st.solver))
        throw InputError("--solver: '" + st.solver + "' is not a solver (jacobi, gauss-seidel, shooting, bicgstab)");
    // Guard against a patch count no machine can hold.
    double patches = s.total_area() / st.max_patch_area;
    if (patches > 5e7)
        throw InputError((o.scene.empty() ? path : o.scene) + ": max_patch_area " + csv_number(st.max_patch_area) +
                         " m² would make about " + csv_number(patches) + " patches (limit 5e7); raise it");
    return s;
}

int run_solve(const CommonOptions& o) {
    auto t0 = std::chrono::steady_clock::now();
    Scene scene = load_scene(o);
    double t_load = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string out = o.out.empty() ? "radsim-out/" + scene.name : o.out;
    make_output_dir(out);

    RunOptions ro;
    ro.settings = scene.settings;
    ro.memory_limit = o.memory_limit;
    ro.checkpoint = o.checkpoint;
    RunResult r;
    {
        ProgressDisplay progress(!o.quiet);
        run_pipeline(scene, ro, r);
    }
    check_stop();
    double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // sensors.csv
    std::ostringstream csv;
    csv << "set,index,x,y,z,nx,ny,nz,E_r,E_g,E_b,lux\n";
    for (size_t s = 0; s < scene.sensor_sets.size(); ++s) {
        const SensorSet& set = scene.sensor_sets[s];
        for (size_t k = 0; k < set.points.size(); ++k) {
            const SensorPoint& p = set.points[k];
            Rgb e = r.sensors[s][k].total();
            csv << set.name << ',' << k;
            for (double v : {p.position.x, p.position.y, p.position.z, p.normal.x, p.normal.y, p.normal.z, e.r, e.g,
                             e.b, to_photometric(e)})
                csv << ',' << csv_number(v);
            csv << '\n';
        }
    }

    nlohmann::json rep;
    rep["scene"] = scene.name;
    rep["scene_file"] = scene.source;
    rep["patches"] = r.mesh.size();
    rep["solver"] = r.solution.method;
    rep["iterations"] = r.solution.iterations;
    rep["residual"] = r.solution.residual;
    rep["converged"] = r.solution.converged;
    rep["tolerance"] = scene.settings.tolerance;
    rep["rays"] = r.rays;
    rep["residual_history"] = r.solution.residual_history.size() > 200
                                  ? std::vector<double>(r.solution.residual_history.end() - 200, r.solution.residual_history.end())
                                  : r.solution.residual_history;
    rep["energy"] = {{"emitted_W", r.energy.emitted},
                     {"absorbed_W", r.energy.absorbed},
                     {"escaped_W", r.energy.escaped},
                     {"balance_rel_error", r.energy.rel_error}};
    nlohmann::json tim;
    tim["load"] = t_load;
    for (auto& [k, v] : r.timings) tim[k] = v;
    tim["total"] = total;
    rep["timings_s"] = tim;
    const MeshingStats& ms = r.mesh_stats;
    rep["meshing"] = {{"input_polygons", ms.input_polygons}, {"regions", ms.regions}, {"patches", ms.patches},
                      {"vertices", ms.vertices}, {"fallback_regions", ms.fallback_regions},
                      {"input_area_m2", ms.input_area}, {"region_area_m2", ms.region_area},
                      {"mesh_area_m2", ms.mesh_area}, {"min_angle_deg", ms.min_angle_deg},
                      {"well_shaped_area_fraction", ms.mesh_area > 0 ? ms.well_shaped_area / ms.mesh_area : 0},
                      {"size_only_regions", ms.size_only_regions}, {"contact_edges", ms.contact_edges},
                      {"covered_area_m2", ms.covered_area},
                      {"recovered_regions", ms.recovered_regions}, {"dropped_area_m2", ms.dropped_area},
                      {"max_patch_area_m2", scene.settings.max_patch_area}};
    {
        nlohmann::json passes = nlohmann::json::array();
        for (auto& rs : r.refine_stats)
            passes.push_back({{"marked", rs.marked}, {"split_edges", rs.split_edges},
                              {"patches_before", rs.patches_before}, {"patches_after", rs.patches_after}});
        rep["refinement"] = passes;
    }
    rep["form_factors"] = {{"rays_per_patch", r.ff.rays_per_patch}, {"matrix_free", r.matrix_free}, {"nonzeros", r.ff.G.nonZeros()},
                           {"skipped_rows", r.ff.skipped_rows}, {"unlit_rows", r.ff.unlit_rows},
                           {"visibility_skipped", r.ff.visibility_skipped},
                           {"shafts_tested", r.ff.shafts_tested}, {"shafts_clear", r.ff.shafts_clear},
                           {"shafts_blocked", r.ff.shafts_blocked},
                           {"emitter_patches", r.ff.emitter_patches}, {"emitter_points", r.ff.emitter_points},
                           {"balance_iterations", r.ff.balance_iterations}, {"balance_row_error_max", r.ff.balance_error},
                           {"balance_row_error_mean", r.ff.balance_mean_error}};
    nlohmann::json sets = nlohmann::json::array();
    for (size_t s = 0; s < scene.sensor_sets.size(); ++s) sets.push_back(sensor_summary(scene.sensor_sets[s], r.sensors[s]));
    rep["sensors"] = sets;
    // Area-weighted averages per material.
    nlohmann::json mats = nlohmann::json::object();
    {
        std::vector<double> area(scene.materials.size()), lux(scene.materials.size());
        std::vector<Rgb> rad(scene.materials.size());
        for (size_t i = 0; i < r.mesh.size(); ++i) {
            int mm = r.mesh.material[i];
            area[mm] += r.mesh.area[i];
            lux[mm] += r.mesh.area[i] * to_photometric(r.solution.irradiance[i]);
            rad[mm] += r.solution.radiosity[i] * r.mesh.area[i];
        }
        for (size_t mm = 0; mm < area.size(); ++mm)
            if (area[mm] > 0)
                mats[scene.materials[mm].name] = {{"area_m2", area[mm]}, {"lux_avg", lux[mm] / area[mm]},
                                                  {"radiosity_avg", {rad[mm].r / area[mm], rad[mm].g / area[mm], rad[mm].b / area[mm]}}};
    }
    rep["materials"] = mats;

    // No output may carry a NaN or an infinity: a non-finite value here is a bug, not a result.
    auto finite = [](const Rgb& c) { return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b); };
    for (size_t i = 0; i < r.mesh.size(); ++i)
        if (!finite(r.solution.radiosity[i]) || !finite(r.solution.irradiance[i]))
            throw std::runtime_error("internal error: non-finite radiosity at patch " + std::to_string(i) +
                                     "; nothing was written");
    for (auto& set : r.sensors)
        for (auto& x : set)
            if (!finite(x.total())) throw std::runtime_error("internal error: non-finite sensor value; nothing was written");
    if (!std::isfinite(r.energy.rel_error)) throw std::runtime_error("internal error: non-finite energy balance");

    // Write everything, each file through a temporary beside it.
    check_stop();
    write_file_atomic(out + "/sensors.csv", csv.str());
    check_stop();
    write_patches_vtp(out + "/patches.vtp", r.mesh, r.solution.radiosity, r.solution.irradiance);
    for (size_t s = 0; s < scene.sensor_sets.size(); ++s) {
        check_stop();
        const SensorSet& set = scene.sensor_sets[s];
        std::vector<Rgb> e;
        for (auto& x : r.sensors[s]) e.push_back(x.total());
        write_sensors_vtk(out + "/sensors_" + set.name + sensor_file_extension(set), set, e);
    }
    check_stop();
    write_file_atomic(out + "/report.json", rep.dump(2) + "\n");
    write_html_report(out);
    check_stop();  // a stop during the writing still ends with 130/143 (the files written are whole)

    if (!o.quiet) {
        std::printf("radsim solve: %s — %zu patches, solver %s, %d iterations, residual %.2e%s\n", scene.name.c_str(),
                    r.mesh.size(), r.solution.method.c_str(), r.solution.iterations, r.solution.residual,
                    r.solution.converged ? "" : " (NOT converged)");
        std::printf("  energy: emitted %.6g W, absorbed %.6g W, escaped %.6g W, balance error %.1e\n",
                    r.energy.emitted, r.energy.absorbed, r.energy.escaped, r.energy.rel_error);
        for (auto& s : sets)
            std::printf("  sensors %-12s %5zu points  lux min %.4g  avg %.4g  max %.4g  U0 %.3f\n",
                        s["name"].get<std::string>().c_str(), s["points"].get<size_t>(), s["lux_min"].get<double>(),
                        s["lux_avg"].get<double>(), s["lux_max"].get<double>(), s["uniformity_U0"].get<double>());
        std::printf("  time: %.2f s (mesh %.2f, form factors %.2f, solve %.2f, sensors %.2f); %zu rays\n", total,
                    tim["mesh"].get<double>(), tim["form_factors"].get<double>(), tim["solve"].get<double>(),
                    tim["sensors"].get<double>(), r.rays);
        std::printf("  wrote %s/{sensors.csv, patches.vtp, report.json, report.html}\n", out.c_str());
    }
    if (!r.solution.converged) {
        std::fprintf(stderr,
                     "radsim: %s: the solver reached max_iterations (%d) at residual %.2e without meeting the tolerance "
                     "%.1e and the 1e-6 energy balance: raise settings.max_iterations or try --solver bicgstab\n",
                     scene.source.c_str(), scene.settings.max_iterations, r.solution.residual, scene.settings.tolerance);
        return 3;
    }
    return 0;
}

}  // namespace radsim
