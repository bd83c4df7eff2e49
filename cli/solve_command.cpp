#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.h"
#include "cli/html_report.h"
#include "cli/progress_display.h"
#include "cli/solve_outputs.h"
#include "core/error.h"
#include "core/output_file.h"
#include "core/photometry.h"
#include "core/progress.h"
#include "core/sampling.h"
#include "core/scene_reader.h"
#include "pipeline/bundled_data.h"
#include "pipeline/checkpoint.h"
#include "pipeline/effort.h"
#include "pipeline/pipeline.h"
#include "pipeline/reuse_file.h"
#include "pipeline/stored_solution.h"
#include "viewer/vtk_output.h"

namespace radsim {

// The daylight factor is of the sky alone (CIE 171:2006, 5.9): it is
// written where nothing else emits light, the sun's beam included.
bool daylight_only(const Scene& scene) {
    if (!scene.sky || !scene.luminaires.empty() || scene.sky->direct_normal_lux > 0) return false;
    for (const InputPolygon& p : scene.polygons)
        if (!scene.materials[size_t(p.material)].exitance.is_zero()) return false;
    return true;
}

void make_output_dir(const std::string& dir) {
    std::string cur;
    std::stringstream ss(dir);
    std::string part;
    if (!dir.empty() && dir[0] == '/') cur = "/";
    while (std::getline(ss, part, '/')) {
        if (part.empty()) continue;
        cur += part + "/";
        if (::mkdir(cur.c_str(), 0777) != 0 && errno != EEXIST)
            throw InputError(dir + ": cannot create the output directory (" + std::strerror(errno) +
                             ")");
    }
    struct stat st;
    if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        throw InputError(dir + ": is not a directory");
    const std::vector<std::string> left = remove_dead_staging(dir);
    if (!left.empty()) {
        std::string names;
        for (const std::string& n : left) names += (names.empty() ? "" : ", ") + n;
        std::fprintf(stderr, "radsim: %s: removed %s, left by %s that no longer exist%s\n",
                     dir.c_str(), names.c_str(), left.size() == 1 ? "a run" : "runs",
                     left.size() == 1 ? "s" : "");
    }
}

namespace {

// Figures EN 12464-1 asks of a work plane: Emin, Eavg, Emax and U0 = Emin/Eavg;
// and the gather's own standard error, largest relative to a point's
// reading, with the points where it stayed above its target.
nlohmann::json sensor_summary(const Scene& scene, const SensorSet& set,
                              const std::vector<SensorReading>& r, const SensorOptions& so) {
    double mn = HUGE_VAL, mx = 0, sum = 0, worst = 0, sky = 0;
    int over = 0;
    size_t inside = 0, facing_backs = 0;
    std::vector<size_t> back_points(scene.materials.size(), 0);  // per material
    for (auto& x : r) {
        if (x.faces_backs()) {
            ++facing_backs;
            if (x.back_material >= 0) ++back_points[size_t(x.back_material)];
        }
        if (x.inside) {  // inside a solid or outside the rooms: not a reading of the design
            ++inside;
            continue;
        }
        double l = to_photometric(x.total());
        mn = std::min(mn, l);
        mx = std::max(mx, l);
        sum += l;
        sky += to_photometric(x.sky);
        const double y = luminance_y(x.total()), rel = y > 0 ? x.std_error / y : 0.0;
        worst = std::max(worst, rel);
        if (rel > so.gather_rel_error * (1 + 1e-9)) ++over;
    }
    const size_t counted = r.size() - inside;
    double avg = counted == 0 ? 0 : sum / double(counted);
    // The materials whose backs those points see, most points first.
    std::vector<size_t> order;
    for (size_t m = 0; m < back_points.size(); ++m)
        if (back_points[m] > 0) order.push_back(m);
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return back_points[a] > back_points[b]; });
    nlohmann::json back_materials = nlohmann::json::array();
    for (size_t m : order)
        back_materials.push_back(
            {{"material", scene.materials[m].name}, {"points", back_points[m]}});
    nlohmann::json out = {{"name", set.name},
                          {"points", r.size()},
                          {"points_inside", inside},
                          {"points_facing_backs", facing_backs},
                          {"back_materials", back_materials},
                          {"lux_min", counted == 0 ? 0 : mn},
                          {"lux_avg", avg},
                          {"lux_max", mx},
                          {"uniformity_U0", avg > 0 ? mn / avg : 0},
                          {"gather",
                           {{"std_error_rel_max", worst},
                            {"target_rel", so.gather_rel_error},
                            {"max_rays", so.max_gather_rays},
                            {"points_over_target", over}}}};
    if (daylight_only(scene)) {  // percent of the unobstructed sky's horizontal illuminance
        const double e_h = scene.sky->diffuse_horizontal_lux;
        out["daylight_factor_min"] = counted == 0 ? 0 : 100 * mn / e_h;
        out["daylight_factor_avg"] = 100 * avg / e_h;
    }
    // The sky component (CIE 171:2006): the sky seen straight, percent of E_h.
    if (scene.sky && scene.sky->diffuse_horizontal_lux > 0)
        out["sky_component_avg"] =
            counted == 0 ? 0 : 100 * sky / double(counted) / scene.sky->diffuse_horizontal_lux;
    return out;
}

// One line on stderr per sensor set with points whose gather stayed above
// its target error at the most rays it may take.
void warn_gather(const nlohmann::json& sets) {
    for (const auto& s : sets) {
        const auto& g = s["gather"];
        const int over = g["points_over_target"].get<int>();
        if (over == 0) continue;
        std::fprintf(stderr,
                     "radsim: warning: sensor set '%s': at %d of %d points the gather's standard "
                     "error stays above its target (%.2g%% of the reading) at its limit of %d "
                     "rays, up to %.2g%%: they see their light through small openings "
                     "(--sensor-rays N takes N rays at every point)\n",
                     s["name"].get<std::string>().c_str(), over, s["points"].get<int>(),
                     100 * g["target_rel"].get<double>(), g["max_rays"].get<int>(),
                     100 * g["std_error_rel_max"].get<double>());
    }
}

// One line on stderr when a sensor set's median error bound stays above the
// tolerance (pipeline/error_estimate.h: refine_to_target stopped short).
void warn_target(const nlohmann::json& rep) {
    const nlohmann::json& e = rep["error_estimate"];
    const std::string why = e["stopped"].get<std::string>();
    const char* because = why == "patch_budget"    ? "finer patches would pass the patch budget"
                          : why == "memory"        ? "finer patches would not fit in memory"
                          : why == "not_converged" ? "the solver did not converge"
                          : why == "not_refined"   ? "--refine makes its own mesh"
                                                 : "the finest mesh radsim refines to was reached";
    for (const auto& s : rep["sensors"]) {
        if (!s.contains("error_estimate")) continue;
        const double median = s["error_estimate"]["bound_rel_median"].get<double>();
        if (s["error_estimate"]["points"].get<int>() == 0 ||
            median <= e["target_rel"].get<double>())
            continue;
        std::fprintf(stderr,
                     "radsim: warning: sensor set '%s': its median error bound %.2g%% is above the "
                     "tolerance of %.2g%% at %zu patches (%s)\n",
                     s["name"].get<std::string>().c_str(), 100 * median,
                     100 * e["target_rel"].get<double>(), rep["patches"].get<size_t>(), because);
    }
}

// One line on stderr per sensor set with points inside a solid or outside
// every room (sensors.csv status "inside").
void warn_inside(const nlohmann::json& sets) {
    for (const auto& s : sets) {
        const size_t inside = s["points_inside"].get<size_t>();
        if (inside == 0) continue;
        std::fprintf(stderr,
                     "radsim: warning: sensor set '%s': %zu of %zu points are inside a solid or "
                     "outside every room (most of their rays meet the backs of surfaces): their "
                     "rows in sensors.csv say \"inside\", and Emin, Eavg and U0 leave them out\n",
                     s["name"].get<std::string>().c_str(), inside, s["points"].get<size_t>());
    }
}

// One line on stderr per sensor set with points that see a fifth or more of
// back faces (SensorReading::faces_backs): a surface over them is wound the
// wrong way, and they read low.
void warn_back_faces(const nlohmann::json& sets) {
    for (const auto& s : sets) {
        const size_t n = s["points_facing_backs"].get<size_t>();
        if (n == 0) continue;
        std::string mats;
        for (const auto& m : s["back_materials"]) {
            if (mats.size() > 80) {
                mats += ", ...";
                break;
            }
            mats += (mats.empty() ? "'" : ", '") + m["material"].get<std::string>() + "'";
        }
        std::fprintf(stderr,
                     "radsim: warning: sensor set '%s': %zu of %zu points see the backs of "
                     "one-sided surfaces over a fifth or more of what they see (material %s): "
                     "wound the wrong way, they absorb the light there and the points read low "
                     "(--fix-orientation, two_sided: true, or fix the model)\n",
                     s["name"].get<std::string>().c_str(), n, s["points"].get<size_t>(),
                     mats.empty() ? "unknown" : mats.c_str());
    }
}

std::string csv_number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

bool ends_with(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// What an earlier run left in `dir` that is not of the run `fingerprint`: the
// sensor files of every set (the new run rewrites those it has), and each
// render (`<camera>_render.json` with its images) recorded for another run.
std::vector<std::string> stale_outputs(const std::string& dir, const std::string& fingerprint) {
    std::vector<std::string> stale;
    DIR* d = ::opendir(dir.c_str());
    if (!d) return stale;
    while (dirent* ent = ::readdir(d)) {
        const std::string f = ent->d_name;
        if (f.rfind("sensors_", 0) == 0 && (ends_with(f, ".vts") || ends_with(f, ".vtp"))) {
            stale.push_back(f);
        } else if (ends_with(f, "_render.json") &&
                   run_fingerprint_of(dir + "/" + f) != fingerprint) {
            const std::string camera = f.substr(0, f.size() - std::string("_render.json").size());
            for (const char* ext : {".png", ".pfm", "_luminance.png", "_render.json"})
                stale.push_back(camera + ext);
        }
    }
    ::closedir(d);
    return stale;
}

}  // namespace

std::string run_fingerprint(const PatchMesh& mesh, const Settings& settings, int rays_per_patch,
                            bool matrix_free, const std::vector<Luminaire>& luminaires,
                            const SkySettings* sky) {
    Settings used = settings;
    used.rays_per_patch = rays_per_patch;
    uint64_t h = checkpoint_fingerprint(mesh, used);
    // What else changes the answer: the solver and where it stops, how the
    // sensors gather, and whether the matrix was stored. (Not the threads: a
    // run's bytes are the same for any number of them.)
    auto mix = [&h](uint64_t v) { h = mix64(h ^ mix64(v + 0x9e3779b97f4a7c15ull)); };
    auto mix_double = [&mix](double v) {
        uint64_t b;
        std::memcpy(&b, &v, 8);
        mix(b);
    };
    mix(uint64_t(settings.solver));
    mix_double(settings.tolerance);
    mix(uint64_t(int64_t(settings.max_iterations)));
    mix(uint64_t(int64_t(settings.sensor_rays)));
    mix(matrix_free ? 1 : 0);
    mix(uint64_t(int64_t(settings.refine_passes)));
    mix(settings.hierarchical ? 1 : 0);
    mix_double(settings.refine_threshold);
    if (!luminaires.empty()) mix(luminaires_fingerprint(luminaires));  // none: as before
    if (sky) {                                                         // likewise
        mix(std::hash<std::string>{}(sky->type));
        mix_double(sky->diffuse_horizontal_lux);
        mix_double(sky->ground_reflectance);
        if (sky->has_sun) {  // where the sun stands shapes the sky
            mix_double(sky->sun.altitude_deg);
            mix_double(sky->sun.azimuth_deg);
            mix_double(sky->site.north_deg);
        }
        if (sky->direct_normal_lux > 0) mix_double(sky->direct_normal_lux);  // none: as before
    }
    char b[24];
    std::snprintf(b, sizeof b, "%016" PRIx64, h);
    return b;
}

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    ::gmtime_r(&t, &tm);
    char b[32];
    std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return b;
}

Scene load_scene(const CommonOptions& o) {
    Scene s = read_scene_file(o.scene.empty() ? bundled_scene_path() : o.scene);
    apply_options(o, s);
    return s;
}

void apply_options(const CommonOptions& o, Scene& s) {
    Settings& st = s.settings;
    if (!o.solver.empty() && !parse_solver(o.solver, st.solver))
        throw InputError("radsim: --solver: '" + o.solver + "' is not a solver (" + solver_names() +
                         ")");
    if (o.tolerance > 0) {
        st.tolerance = o.tolerance;
        st.tolerance_given = true;
    }
    if (o.max_patch_area > 0) {
        st.max_patch_area = o.max_patch_area;
        st.max_patch_area_given = true;
    }
    if (!o.mesh.empty()) {
        if (o.mesh != "uniform" && o.mesh != "hierarchical")
            throw InputError("radsim: --mesh: '" + o.mesh +
                             "' is not a mesh method (uniform, hierarchical)");
        st.hierarchical = o.mesh == "hierarchical";
    }
    if (o.seed >= 0) st.seed = uint64_t(o.seed);
    if (o.threads >= 0) st.threads = o.threads;
    if (o.rays_per_patch > 0) st.rays_per_patch = o.rays_per_patch;
    if (o.sensor_rays > 0) st.sensor_rays = o.sensor_rays;
    if (o.refine >= 0) st.refine_passes = o.refine;
    if (o.matrix_free) st.matrix_free = true;
    if (o.fix_orientation) st.fix_orientation = true;
    if (o.no_error_estimate) st.error_estimate = false;
    for (const std::string& w : s.warnings)
        std::fprintf(stderr, "radsim: warning: %s\n", w.c_str());
    // Guard against a patch count no machine can hold.
    double patches = s.total_area() / st.max_patch_area;
    if (patches > 5e7 && !st.hierarchical)
        throw InputError(s.source + ": max_patch_area " + csv_number(st.max_patch_area) +
                         " m² would make about " + csv_number(patches) +
                         " patches (limit 5e7); raise it");
}

namespace {

// sensors.csv (interface.md): one row per sensor point, in scene order.
std::string sensors_csv(const Scene& scene, const RunResult& r) {
    std::ostringstream csv;
    // Under a sky, the daylight factor: the illuminance as a percentage of the
    // unobstructed sky's horizontal illuminance (CIE 171:2006, 5.9; core/sky.h).
    // With electric light as well its field is empty (daylight_only).
    const double e_h = scene.sky ? scene.sky->diffuse_horizontal_lux : 0;
    const bool daylight = daylight_only(scene);
    // With the error estimate, lux_error last: the point's bound (about 95%)
    // in lux (pipeline/error_estimate.h); empty where the point is inside.
    const bool errors = r.error_estimate.estimated;
    csv << "set,index,x,y,z,nx,ny,nz,E_r,E_g,E_b,lux,lux_direct,lux_reflected,status"
        << (scene.sky ? ",daylight_factor,sky_component" : "") << (errors ? ",lux_error\n" : "\n");
    for (size_t s = 0; s < scene.sensor_sets.size(); ++s) {
        const SensorSet& set = scene.sensor_sets[s];
        for (size_t k = 0; k < set.points.size(); ++k) {
            const SensorPoint& p = set.points[k];
            const SensorReading& reading = r.sensors[s][k];
            const Rgb e = reading.total();
            csv << set.name << ',' << k;
            for (double v : {p.position.x, p.position.y, p.position.z, p.normal.x, p.normal.y,
                             p.normal.z, e.r, e.g, e.b, to_photometric(e),
                             to_photometric(reading.direct), to_photometric(reading.indirect)})
                csv << ',' << csv_number(v);
            csv << ',' << (reading.inside ? "inside" : "ok");
            if (scene.sky) csv << ',';
            if (daylight) csv << csv_number(100 * to_photometric(e) / e_h);  // else empty
            // The sky component: the sky seen straight (CIE 171:2006), percent of E_h.
            if (scene.sky) csv << ',' << csv_number(100 * to_photometric(reading.sky) / e_h);
            if (errors) {
                csv << ',';
                const double u = r.error_estimate.bound[s][k];
                if (std::isfinite(u)) csv << csv_number(kLuminousEfficacy * u);
            }
            csv << '\n';
        }
    }

    return csv.str();
}

// What a solution's iteration count counts: shooting's are shots (one
// patch's unshot power sent out), Jacobi's and Gauss-Seidel's sweeps over all
// patches, BiCGSTAB's Krylov iterations (the most of its three channels).
const char* iterations_unit(SolverMethod m) {
    switch (m) {
        case SolverMethod::Shooting:
            return "shots";
        case SolverMethod::Jacobi:
        case SolverMethod::GaussSeidel:
            return "sweeps";
        case SolverMethod::BiCGSTAB:
            break;
    }
    return "iterations";
}

}  // namespace

// What --fix-orientation reversed (report.json's "orientation.repaired" and a
// render's): per material and reason, largest area first.
nlohmann::json repair_report(const Scene& scene, const OrientationRepair& rep) {
    nlohmann::json groups = nlohmann::json::array();
    for (const RepairedGroup& g : rep.groups)
        groups.push_back({{"material", scene.materials[size_t(g.material)].name},
                          {"reason", repair_reason_name(g.reason)},
                          {"polygons", g.polygons},
                          {"regions", g.regions},
                          {"area_m2", g.area_m2}});
    return groups;
}

// One line on stderr per material and reason that --fix-orientation reversed.
void print_repair(const Scene& scene, const OrientationRepair& rep) {
    static const char* why[] = {
        "to agree with the surfaces it shares edges with",
        "to face out of the closed solid it bounds",
        "to face into the closed room around a luminaire",
        "to face the light",
        "to send its light onto fronts",
    };
    for (const RepairedGroup& g : rep.groups)
        std::fprintf(stderr,
                     "radsim: fix-orientation: reversed %zu polygon%s of material '%s' (%d "
                     "region%s, %.3g m²) %s\n",
                     g.polygons, g.polygons == 1 ? "" : "s",
                     scene.materials[size_t(g.material)].name.c_str(), g.regions,
                     g.regions == 1 ? "" : "s", g.area_m2, why[int(g.reason)]);
    if (rep.groups.empty())
        std::fprintf(stderr,
                     "radsim: fix-orientation: every surface already faces the light (%zu "
                     "components, %zu closed)\n",
                     rep.components, rep.closed_components);
}

namespace {

// report.json's "orientation": the materials whose back faces receive light and
// the emitters whose light lands on backs (orientation.h), above its floor, and
// with --fix-orientation what it reversed.
nlohmann::json orientation_report(const Scene& scene, const RunResult& r) {
    const Orientation& o = r.orientation;
    nlohmann::json mats = nlohmann::json::array(), emitters = nlohmann::json::array();
    for (auto& m : o.materials)
        mats.push_back({{"material", scene.materials[size_t(m.material)].name},
                        {"back_share", m.back_share},
                        {"back_W", m.back_W},
                        {"front_W", m.front_W},
                        {"regions", m.regions},
                        {"area_m2", m.area_m2},
                        {"suspect", m.suspect}});
    for (auto& e : o.emitters)
        emitters.push_back({{"material", scene.materials[size_t(e.material)].name},
                            {"back_share", e.back_share},
                            {"back_W", e.back_W},
                            {"emitted_W", e.emitted_W},
                            {"suspect", e.suspect}});
    nlohmann::json out = {{"materials", mats}, {"emitters", emitters}};
    if (r.repaired) out["repaired"] = repair_report(scene, r.repair);
    return out;
}

// One line on stderr per material or emitter that the orientation check suspects.
void warn_orientation(const Scene& scene, const Orientation& o, bool repaired) {
    const char* cure = repaired ? "left after --fix-orientation: two_sided: true, or fix the model"
                                : "--fix-orientation, two_sided: true, or fix the model";
    for (auto& m : o.materials)
        if (m.suspect)
            std::fprintf(stderr,
                         "radsim: warning: %.0f%% of the light reaching material '%s' lands on its "
                         "back faces (%.3g W, %d region%s, %.3g m²): is it wound the wrong way? "
                         "(%s)\n",
                         100 * m.back_share, scene.materials[size_t(m.material)].name.c_str(),
                         m.back_W, m.regions, m.regions == 1 ? "" : "s", m.area_m2, cure);
    for (auto& e : o.emitters)
        if (e.suspect)
            std::fprintf(stderr,
                         "radsim: warning: %.0f%% of the light of emitting material '%s' (%.3g of "
                         "%.3g W) lands on the back faces of one-sided surfaces and is absorbed: "
                         "does it face a surface wound the wrong way? (%s)\n",
                         100 * e.back_share, scene.materials[size_t(e.material)].name.c_str(),
                         e.back_W, e.emitted_W, cure);
}

// report.json (interface.md and README, "What it writes").
nlohmann::json solve_report(const Scene& scene, const RunResult& r, double t_load, double total,
                            const std::string& fingerprint) {
    nlohmann::json rep;
    rep["scene"] = scene.name;
    rep["scene_file"] = scene.source;
    rep["warnings"] = scene.warnings;
    rep["patches"] = r.mesh.size();
    rep["solver"] = solver_name(r.solution.method);
    rep["mesh"] = r.hierarchical ? "hierarchical" : "uniform";
    if (r.hierarchical) {
        const HierarchicalStats& h = r.hierarchy;
        rep["hierarchy"] = {{"input_elements", h.input_elements},
                            {"clusters", h.clusters},
                            {"nodes", h.nodes},
                            {"leaves", h.leaves},
                            {"links", h.links},
                            {"cluster_links", h.cluster_links},
                            {"partial_links", h.partial_links},
                            {"shadow_refinements", h.shadow_refinements},
                            {"direct_refinements", h.direct_refinements},
                            {"culled_links", h.culled_links},
                            {"links_estimated", h.links_estimated},
                            {"passes", h.passes},
                            {"refinement_done", h.refinement_done},
                            {"resolution_area_m2", h.resolution_area},
                            {"link_memory_mb", h.link_bytes / 1e6},
                            {"row_sum_min", h.row_sum_min},
                            {"row_sum_mean", h.row_sum_mean},
                            {"row_sum_max", h.row_sum_max},
                            {"rows_over_one", h.rows_over_one},
                            {"rows_conserved_share", h.rows_conserved_share},
                            {"row_scale_p01", h.row_scale_p01},
                            {"row_scale_p99", h.row_scale_p99},
                            {"back_W", h.back_W},
                            {"coverage_s", h.coverage_seconds}};
    }
    rep["iterations"] = r.solution.iterations;
    rep["iterations_unit"] = iterations_unit(r.solution.method);
    rep["residual"] = r.solution.residual;
    rep["converged"] = r.solution.converged;
    rep["tolerance"] = scene.settings.tolerance;
    rep["rays"] = r.rays;
    rep["residual_history"] = r.solution.residual_history.size() > 200
                                  ? std::vector<double>(r.solution.residual_history.end() - 200,
                                                        r.solution.residual_history.end())
                                  : r.solution.residual_history;
    rep["energy"] = {{"emitted_W", r.energy.emitted},
                     {"absorbed_W", r.energy.absorbed},
                     {"escaped_W", r.energy.escaped},
                     {"balance_rel_error", r.energy.rel_error},
                     {"escaped_by_rays_W", r.energy.escaped_rays},
                     {"excess_W", r.energy.excess}};
    // Light that crossed clear glass (counted once: the pane took it first).
    if (scene.glazed()) rep["energy"]["transmitted_W"] = r.energy.transmitted;
    if (scene.diffusing()) rep["energy"]["diffused_W"] = r.energy.diffused;
    if (!scene.luminaires.empty()) {
        // The luminaires and their first shot (W, grey): emitted = front +
        // back + escaped, with the quadrature's excess over a luminaire's
        // flux taken out (solvers/lights/point_lights.h).
        LuminaireShot ls = r.luminaires;  // less the sky's part
        ls.emitted -= r.sky_shot.emitted;
        ls.front -= r.sky_shot.front;
        ls.back -= r.sky_shot.back;
        ls.transmitted -= r.sky_shot.transmitted;
        nlohmann::json list = nlohmann::json::array();
        for (const Luminaire& l : scene.luminaires)
            list.push_back({{"name", l.name}, {"lumens", l.lumens()}});
        rep["luminaires"] = {{"count", scene.luminaires.size()},
                             {"lumens", r.point_lights ? r.point_lights->lumens() : 0.0},
                             {"maintenance_factor", scene.maintenance_factor},
                             {"first_shot",
                              {{"emitted_W", ls.emitted},
                               {"front_W", ls.front},
                               {"back_W", ls.back},
                               {"escaped_W", ls.escaped},
                               {"escaped_by_rays_W", ls.escaped_rays},
                               {"excess_W", ls.excess}}},
                             {"list", list}};
        if (scene.glazed()) rep["luminaires"]["first_shot"]["transmitted_W"] = ls.transmitted;
    }
    if (scene.sky) {
        // The sky and its first shot (W, grey): the light that lands on the
        // model, on fronts and on the backs of one-sided surfaces (the outside
        // of a building's shell), solvers/lights/sky_light.h.
        const SkySettings& sk = *scene.sky;
        const Sky sky(sk);
        rep["sky"] = {{"type", sk.type},
                      {"sun", sk.has_sun ? nlohmann::json{{"altitude_deg", sk.sun.altitude_deg},
                                                          {"azimuth_deg", sk.sun.azimuth_deg}}
                                         : nlohmann::json(nullptr)},
                      {"diffuse_horizontal_lux", sk.diffuse_horizontal_lux},
                      {"direct_normal_lux", sk.direct_normal_lux},
                      {"brightness", sk.brightness_modelled ? "date_time" : "given"},
                      {"ground_reflectance", sk.ground_reflectance},
                      {"zenith_cd_m2", sky.zenith_cd_m2()},
                      {"daylight_factor", daylight_only(scene)},
                      {"first_shot",
                       {{"landed_W", r.sky_shot.emitted},
                        {"front_W", r.sky_shot.front},
                        {"back_W", r.sky_shot.back},
                        {"sun_W", r.sky_shot.sun}}}};
        if (scene.glazed()) rep["sky"]["first_shot"]["transmitted_W"] = r.sky_shot.transmitted;
        if (sk.brightness_modelled && sk.general_type == 12) rep["sky"]["turbidity"] = sk.turbidity;
    }
    nlohmann::json tim;
    tim["load"] = t_load;
    for (auto& [k, v] : r.timings) tim[k] = v;
    tim["total"] = total;
    rep["timings_s"] = tim;
    const MeshingStats& ms = r.mesh_stats;
    rep["meshing"] = {
        {"input_polygons", ms.input_polygons},
        {"regions", ms.regions},
        {"patches", ms.patches},
        {"vertices", ms.vertices},
        {"fallback_regions", ms.fallback_regions},
        {"input_area_m2", ms.input_area},
        {"region_area_m2", ms.region_area},
        {"mesh_area_m2", ms.mesh_area},
        {"min_angle_deg", ms.min_angle_deg},
        {"well_shaped_area_fraction", ms.mesh_area > 0 ? ms.well_shaped_area / ms.mesh_area : 0},
        {"size_only_regions", ms.size_only_regions},
        {"contact_edges", ms.contact_edges},
        {"covered_area_m2", ms.covered_area},
        {"recovered_regions", ms.recovered_regions},
        {"dropped_area_m2", ms.dropped_area},
        {"max_patch_area_m2", r.hierarchical ? scene.settings.max_patch_area : r.patch_size.area},
        {"patch_area_from", r.hierarchical || !r.patch_size.from_scene
                                ? "given"
                                : (r.patch_size.budget ? "patch_budget" : "mean_free_path")},
        {"mean_free_path_m", r.patch_size.mean_free_path}};
    {
        nlohmann::json passes = nlohmann::json::array();
        for (auto& rs : r.refine_stats)
            passes.push_back({{"marked", rs.marked},
                              {"split_edges", rs.split_edges},
                              {"patches_before", rs.patches_before},
                              {"patches_after", rs.patches_after}});
        rep["refinement"] = passes;
    }
    rep["form_factors"] = {{"rays_per_patch", r.ff.rays_per_patch},
                           {"matrix_free", r.matrix_free},
                           {"nonzeros", r.ff.G.nonZeros()},
                           {"skipped_rows", r.ff.skipped_rows},
                           {"unlit_rows", r.ff.unlit_rows},
                           {"visibility_skipped", r.ff.visibility_skipped},
                           {"shafts_tested", r.ff.shafts_tested},
                           {"shafts_clear", r.ff.shafts_clear},
                           {"shafts_blocked", r.ff.shafts_blocked},
                           {"emitter_patches", r.ff.emitter_patches},
                           {"emitter_points", r.ff.emitter_points},
                           {"balance_iterations", r.ff.balance_iterations},
                           {"balance_row_error_max", r.ff.balance_error},
                           {"balance_row_error_mean", r.ff.balance_mean_error},
                           {"rows_over_one", r.ff.rows_over_one},
                           {"excess_area_m2", r.ff.excess_area}};
    {
        // The surfaces whose rows summed past conservation, largest first.
        nlohmann::json by = nlohmann::json::array();
        for (size_t k = 0; k < r.ff.excess_by_material.size() && k < 10; ++k)
            by.push_back(
                {{"material", scene.materials[size_t(r.ff.excess_by_material[k].first)].name},
                 {"excess_area_m2", r.ff.excess_by_material[k].second}});
        rep["form_factors"]["excess_by_material"] = by;
    }
    nlohmann::json sets = nlohmann::json::array();
    const SensorErrorEstimate& ee = r.error_estimate;
    for (size_t s = 0; s < scene.sensor_sets.size(); ++s) {
        sets.push_back(sensor_summary(scene, scene.sensor_sets[s], r.sensors[s], r.sensor_options));
        // The set's error estimate (pipeline/error_estimate.h), relative to
        // the points' readings: bounds at about 95%, and their two parts.
        if (ee.estimated)
            sets.back()["error_estimate"] = {{"points", ee.sets[s].points},
                                             {"bound_rel_median", ee.sets[s].bound_rel_median},
                                             {"bound_rel_max", ee.sets[s].bound_rel_max},
                                             {"solution_rel", ee.sets[s].solution_rel},
                                             {"gather_rel_rms", ee.sets[s].gather_rel_rms}};
    }
    rep["sensors"] = sets;
    if (ee.estimated)
        rep["error_estimate"] = {
            {"method", r.hierarchical ? "coarser_hierarchy" : "coarser_patches"},
            {"target_rel", ee.target_rel},
            {"met", ee.met},
            {"refined_levels", ee.levels},
            {"stopped", ee.stopped},
            {"solver_rel", ee.solver_rel},
            {"coarse_patch_area_m2", ee.coarse_patch_area},
            {"coarse_patches", ee.coarse_patches},
            {"seconds", ee.seconds}};
    else if (!r.error_estimate.skipped.empty())
        rep["error_estimate"] = {{"skipped", r.error_estimate.skipped}};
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
                mats[scene.materials[mm].name] = {
                    {"area_m2", area[mm]},
                    {"lux_avg", lux[mm] / area[mm]},
                    {"radiosity_avg",
                     {rad[mm].r / area[mm], rad[mm].g / area[mm], rad[mm].b / area[mm]}}};
    }
    rep["materials"] = mats;
    rep["orientation"] = orientation_report(scene, r);
    rep["run"] = {{"fingerprint", fingerprint}, {"finished", utc_now()}};
    // What the run took from an earlier one (interface.md, "Additions",
    // Reuse; pipeline/reuse.h): "mesh", "form_factors".
    rep["reused"] = r.reused;

    return rep;
}

// No output may carry a NaN or an infinity: a non-finite value is a bug, not a result.
void check_finite(const RunResult& r) {
    auto finite = [](const Rgb& c) {
        return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b);
    };
    for (size_t i = 0; i < r.mesh.size(); ++i)
        if (!finite(r.solution.radiosity[i]) || !finite(r.solution.irradiance[i]))
            throw std::runtime_error("internal error: non-finite radiosity at patch " +
                                     std::to_string(i) + "; nothing was written");
    for (auto& set : r.sensors)
        for (auto& x : set)
            if (!finite(x.total()))
                throw std::runtime_error(
                    "internal error: non-finite sensor value; nothing was written");
    if (!std::isfinite(r.energy.rel_error))
        throw std::runtime_error("internal error: non-finite energy balance");
}

void print_summary(const Scene& scene, const RunResult& r, const nlohmann::json& rep, double total,
                   const std::string& out) {
    const nlohmann::json& tim = rep["timings_s"];
    const nlohmann::json& sets = rep["sensors"];
    std::printf("radsim solve: %s — %zu patches, solver %s, %d %s, residual %.2e%s\n",
                scene.name.c_str(), r.mesh.size(), solver_name(r.solution.method),
                r.solution.iterations, iterations_unit(r.solution.method), r.solution.residual,
                r.solution.converged ? "" : " (NOT converged)");
    std::printf("  energy: emitted %.6g W, absorbed %.6g W, escaped %.6g W, balance error %.1e\n",
                r.energy.emitted, r.energy.absorbed, r.energy.escaped, r.energy.rel_error);
    if (scene.glazed())
        std::printf("  glazing: %.6g W crossed clear glass\n", r.energy.transmitted);
    if (scene.diffusing())
        std::printf("  glazing: %.6g W sent on through diffusing glazing\n", r.energy.diffused);
    if (!r.hierarchical && r.patch_size.from_scene) {
        char why[96];
        if (r.patch_size.budget)
            std::snprintf(why, sizeof why, "coarsened to the patch budget");
        else if (r.patch_size.mean_free_path > 0)
            std::snprintf(why, sizeof why, "edges of 1/%.0f of the mean free path, %.3g m",
                          kEdgesPerFreePath, r.patch_size.mean_free_path);
        else
            std::snprintf(why, sizeof why, "edges of 1/30 of the scene's diagonal");
        std::printf("  patch area: %.3g m² (%s; max_patch_area sets it)\n", r.patch_size.area, why);
    }
    if (scene.sky)
        std::printf(
            "  sky: %s, %.6g lx horizontal%s, ground %.3g: %.6g W land on the model (%.3g W on "
            "the backs of one-sided surfaces)\n",
            scene.sky->type.c_str(), scene.sky->diffuse_horizontal_lux,
            scene.sky->brightness_modelled ? " (from the date and time)" : "",
            scene.sky->ground_reflectance, r.sky_shot.emitted, r.sky_shot.back);
    if (scene.sky && scene.sky->direct_normal_lux > 0)
        std::printf(
            "  sun: %.6g lx direct normal at altitude %.1f°, azimuth %.1f°: %.6g W of it land\n",
            scene.sky->direct_normal_lux, scene.sky->sun.altitude_deg, scene.sky->sun.azimuth_deg,
            r.sky_shot.sun);
    if (r.point_lights)
        std::printf("  luminaires: %zu, %.6g lm (maintenance factor %.3g)\n",
                    scene.luminaires.size(), r.point_lights->lumens(), scene.maintenance_factor);
    if (r.ff.rows_over_one > 0)
        std::printf(
            "  form factors: %zu rows summed past conservation and were bounded (%.3g m², most "
            "on %s)\n",
            r.ff.rows_over_one, r.ff.excess_area,
            scene.materials[size_t(r.ff.excess_by_material.front().first)].name.c_str());
    if (r.repaired)
        std::printf("  orientation: --fix-orientation reversed %zu polygons (%.4g m²) in %.2f s\n",
                    r.repair.reversed_polygons, r.repair.reversed_area_m2, r.repair.seconds);
    if (r.orientation.suspects() > 0)
        std::printf(
            "  orientation: %zu suspect material%s, light on back faces (see the warnings)\n",
            r.orientation.suspects(), r.orientation.suspects() == 1 ? "" : "s");
    if (rep.contains("error_estimate") && rep["error_estimate"].contains("refined_levels") &&
        rep["error_estimate"]["refined_levels"].get<int>() > 0)
        std::printf("  patches refined %d time%s to meet the tolerance of %.2g%% (%s)\n",
                    rep["error_estimate"]["refined_levels"].get<int>(),
                    rep["error_estimate"]["refined_levels"].get<int>() == 1 ? "" : "s",
                    100 * rep["error_estimate"]["target_rel"].get<double>(),
                    rep["error_estimate"]["met"].get<bool>() ? "met" : "not met");
    for (auto& s : sets) {
        char error[64] = "";
        if (s.contains("error_estimate"))
            std::snprintf(error, sizeof error, "  error <= %.2g%% (median), %.2g%% (worst)",
                          100 * s["error_estimate"]["bound_rel_median"].get<double>(),
                          100 * s["error_estimate"]["bound_rel_max"].get<double>());
        std::printf("  sensors %-12s %5zu points  lux min %.4g  avg %.4g  max %.4g  U0 %.3f%s\n",
                    s["name"].get<std::string>().c_str(), s["points"].get<size_t>(),
                    s["lux_min"].get<double>(), s["lux_avg"].get<double>(),
                    s["lux_max"].get<double>(), s["uniformity_U0"].get<double>(), error);
    }
    std::printf(
        "  time: %.2f s (mesh %.2f, form factors %.2f, solve %.2f, sensors %.2f); %zu rays\n",
        total, tim["mesh"].get<double>(), tim["form_factors"].get<double>(),
        tim["solve"].get<double>(), tim["sensors"].get<double>(), r.rays);
    std::printf("  wrote %s/{sensors.csv, patches.vtp, report.json, report.html}\n", out.c_str());
}

}  // namespace

SolveOutputs solve_outputs(const Scene& scene, const RunResult& r, double t_load, double total) {
    SolveOutputs o;
    o.sensors_csv = sensors_csv(scene, r);
    o.fingerprint = run_fingerprint(r.mesh, scene.settings, r.ff.rays_per_patch, r.matrix_free,
                                    scene.luminaires, scene.sky ? &*scene.sky : nullptr);
    o.report = solve_report(scene, r, t_load, total, o.fingerprint);
    check_finite(r);
    return o;
}

void write_solve_outputs(const Scene& scene, const RunResult& r, const SolveOutputs& o,
                         const std::string& out, const std::string& cache, bool reuse_file) {
    make_output_dir(out);
    // Write the set in a staging directory, then rename it into place whole,
    // with what earlier runs left that is not of this run removed.
    check_stop();
    OutputSet files(out);
    files.write("sensors.csv", o.sensors_csv);
    check_stop();
    files.write("patches.vtp",
                patches_vtp_data(r.mesh, r.solution.radiosity, r.solution.irradiance));
    for (size_t s = 0; s < scene.sensor_sets.size(); ++s) {
        check_stop();
        const SensorSet& set = scene.sensor_sets[s];
        std::vector<Rgb> e;
        for (auto& x : r.sensors[s]) e.push_back(x.total());
        files.write("sensors_" + set.name + sensor_file_extension(set), sensors_vtk_data(set, e));
    }
    check_stop();
    // For a later `radsim render` of the same scene and settings
    // (pipeline/stored_solution.h), in the output set or in the --cache directory.
    std::string stored = stored_solution_data(solution_key(scene, scene.settings), r);
    // For a later `radsim solve` of a changed scene (pipeline/reuse_file.h), likewise.
    std::string reuse = reuse_file ? reuse_file_data(r) : std::string();
    if (cache.empty()) {
        files.write(kStoredSolutionFile, stored);
        if (!reuse.empty()) files.write(kReuseFile, reuse);
    }
    check_stop();
    files.write("report.json", o.report.dump(2) + "\n");
    files.write("report.html", html_report_page(o.report, out));
    check_stop();
    files.commit(stale_outputs(out, o.fingerprint));
    check_stop();  // a stop during the commit still ends with 130/143 (the set is whole)
    if (!cache.empty()) {
        make_output_dir(cache);
        write_file_atomic(cache + "/" + kStoredSolutionFile, stored);
        if (!reuse.empty()) write_file_atomic(cache + "/" + kReuseFile, reuse);
    }
}

int run_solve(const CommonOptions& o) {
    auto t0 = std::chrono::steady_clock::now();
    ProgressDisplay progress(!o.quiet);
    progress_begin("loading", 0, "");
    Scene scene = load_scene(o);
    double t_load = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string out = o.out.empty() ? "radsim-out/" + scene.name : o.out;
    make_output_dir(out);

    RunOptions ro;
    ro.settings = scene.settings;
    ro.memory_limit = o.memory_limit;
    ro.checkpoint = o.checkpoint;
    ro.estimate_error = true;
    // What an earlier solve into the same directory (or --cache) left that
    // still holds (pipeline/reuse_file.h), read once the mesh's key is known
    // (with --fix-orientation, that of the repaired scene).
    ReuseCache reuse;
    reuse.keep = false;
    ro.reuse = &reuse;
    const std::string reuse_path = (o.cache.empty() ? out : o.cache) + "/" + kReuseFile;
    ro.load_reuse = [&reuse_path](uint64_t key, ReuseCache& c) {
        read_reuse_file(reuse_path, key, c);
    };
    RunResult r;
    run_pipeline(scene, ro, r);
    progress.stop();
    check_stop();
    double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const SolveOutputs files = solve_outputs(scene, r, t_load, total);
    write_solve_outputs(scene, r, files, out, o.cache);
    const nlohmann::json& rep = files.report;

    if (r.repaired) print_repair(scene, r.repair);
    warn_orientation(scene, r.orientation, r.repaired);
    if (r.error_estimate.estimated && !r.error_estimate.met) warn_target(rep);
    if (!r.error_estimate.skipped.empty())
        std::fprintf(stderr,
                     "radsim: warning: the sensors' error estimate was skipped: its solve on "
                     "coarser patches reached a limit (%s)\n",
                     r.error_estimate.skipped.c_str());
    warn_gather(rep["sensors"]);
    warn_inside(rep["sensors"]);
    warn_back_faces(rep["sensors"]);
    if (r.hierarchical && !r.hierarchy.refinement_done)
        std::fprintf(stderr,
                     "radsim: warning: the hierarchy's refinement stopped at its limit of %d "
                     "passes with links still splitting: the answer may be short of the "
                     "tolerance\n",
                     r.hierarchy.passes);
    if (!o.quiet) print_summary(scene, r, rep, total, out);
    if (!r.solution.converged) {
        std::fprintf(stderr,
                     "radsim: %s: the solver reached max_iterations (%d) at residual %.2e without "
                     "meeting its residual of %.1e (a hundredth of the tolerance) and the 1e-6 "
                     "energy balance: raise settings.max_iterations or try --solver bicgstab\n",
                     scene.source.c_str(), scene.settings.max_iterations, r.solution.residual,
                     solver_residual(target_error(scene.settings)));
        return 3;
    }
    return 0;
}

}  // namespace radsim
