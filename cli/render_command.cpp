// `radsim render`: the final-gather view of the radiosity solution, or the
// independent render of the same camera by path, light or bidirectional
// path tracing,
// as linear PFM and a tone-mapped PNG (plus an optional false-colour
// luminance map).
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/html_report.h"
#include "cli/progress_display.h"
#include "core/bitmap_font.h"
#include "core/error.h"
#include "core/image.h"
#include "core/output_file.h"
#include "core/photometry.h"
#include "core/progress.h"
#include "pipeline/effort.h"
#include "pipeline/pipeline.h"
#include "pipeline/stored_solution.h"
#include "solvers/views/bidirectional.h"
#include "solvers/views/final_gather.h"
#include "solvers/views/light_tracer.h"
#include "solvers/views/path_tracer.h"
#include "solvers/views/photon_mapper.h"
#include "solvers/views/progressive.h"
#include "solvers/views/view_probe.h"
#include "viewer/vtk_output.h"

namespace radsim {

void make_output_dir(const std::string& dir);  // solve_command.cpp
nlohmann::json repair_report(const Scene& scene,
                             const OrientationRepair& rep);           // solve_command.cpp
void print_repair(const Scene& scene, const OrientationRepair& rep);  // solve_command.cpp

namespace {

// <camera>_render.json's "view": what the camera's probe saw (view_probe.h).
nlohmann::json view_report(const Scene& scene, const ViewProbe& p) {
    nlohmann::json mats = nlohmann::json::array();
    for (auto& [m, n] : p.back_materials)
        mats.push_back({{"material", scene.materials[size_t(m)].name}, {"share", p.share(n)}});
    return {{"probe_rays", p.rays},
            {"front_share", p.share(p.front)},
            {"back_share", p.share(p.back)},
            {"miss_share", p.share(p.miss)},
            {"back_materials", mats}};
}

// One line on stderr when the camera sees nothing, or sees backs of surfaces.
void warn_view(const Scene& scene, const Camera& cam, const ViewProbe& p) {
    if (p.sees_nothing()) {
        if (scene.sky) return;  // it sees the sky
        std::fprintf(stderr,
                     "radsim: warning: camera '%s' sees no surface (none of %d rays through its "
                     "image meets one): it is outside the model and aimed away from it, or its "
                     "eye and target are wrong; the image is black\n",
                     cam.name.c_str(), p.rays);
        return;
    }
    if (!p.sees_backs()) return;
    std::string mats;
    for (auto& [m, n] : p.back_materials) {
        if (mats.size() > 80) {
            mats += ", ...";
            break;
        }
        char share[32];
        std::snprintf(share, sizeof share, " %.0f%%", 100 * p.share(n));
        mats += (mats.empty() ? "'" : ", '") + scene.materials[size_t(m)].name + "'" + share;
    }
    const bool inside = 2 * p.back > p.front + p.back;
    std::fprintf(stderr,
                 "radsim: warning: camera '%s': %.0f%% of its view is the backs of one-sided "
                 "surfaces (material %s), black in the image: %s (--fix-orientation, two_sided: "
                 "true, or fix the model)\n",
                 cam.name.c_str(), 100 * p.share(p.back), mats.c_str(),
                 inside ? "is the camera inside a solid or outside the building, or are they wound "
                          "the wrong way?"
                        : "are they wound the wrong way?");
}

// False-colour luminance (cd/m²), log scale over `range` when given (so that
// variants compare), else from the 1st to the 99th percentile, with a colour
// bar, its tick values and the unit along the right edge.
std::vector<uint8_t> luminance_map(const Image& img, const std::vector<double>& range, double& lo,
                                   double& hi) {
    std::vector<double> lum(img.pixels.size());
    for (size_t i = 0; i < lum.size(); ++i) lum[i] = to_photometric(img.pixels[i]);
    if (range.size() == 2) {
        lo = range[0];
        hi = range[1];
    } else {
        std::vector<double> sorted = lum;
        std::sort(sorted.begin(), sorted.end());
        hi = std::max(1e-6, sorted[size_t(0.99 * (sorted.size() - 1))]);
        lo = std::max(hi * 1e-3, sorted[size_t(0.01 * (sorted.size() - 1))]);
        if (hi <= lo) hi = lo * 10;
    }
    const int scale = std::max(1, img.height / 240);
    const int label_w = text_width("0.000e+00", scale) + 4 * scale;
    const int bar = std::max(8, img.width / 32);
    const int legend = bar + label_w + 4 * scale;
    const int width = img.width + legend;
    std::vector<double> canvas(size_t(width) * img.height, 0.0);
    for (int y = 0; y < img.height; ++y) {
        for (int x = 0; x < img.width; ++x)
            canvas[size_t(y) * width + x] = lum[size_t(y) * img.width + x];
        double t = 1.0 - double(y) / std::max(1, img.height - 1);
        for (int x = img.width + 2 * scale; x < img.width + 2 * scale + bar; ++x)
            canvas[size_t(y) * width + x] = lo * std::pow(hi / lo, t);
    }
    std::vector<uint8_t> rgb = false_colour(canvas, width, img.height, lo, hi, true);
    // Legend background, ticks and labels.
    const uint8_t white[3] = {255, 255, 255}, black[3] = {0, 0, 0};
    for (int y = 0; y < img.height; ++y)
        for (int x = img.width + 2 * scale + bar; x < width; ++x)
            for (int c = 0; c < 3; ++c) rgb[(size_t(y) * width + x) * 3 + c] = 0;
    for (int x = img.width; x < img.width + 2 * scale; ++x)
        for (int y = 0; y < img.height; ++y)
            for (int c = 0; c < 3; ++c) rgb[(size_t(y) * width + x) * 3 + c] = 0;
    const int ticks = 5;
    for (int k = 0; k < ticks; ++k) {
        double t = double(k) / (ticks - 1);
        double v = lo * std::pow(hi / lo, t);
        int y = int(std::lround((1 - t) * (img.height - 1)));
        char buf[32];
        std::snprintf(buf, sizeof buf, v >= 0.01 && v < 1e5 ? "%.4g" : "%.2e", v);
        int ty = std::clamp(y - 3 * scale, 0, img.height - 7 * scale);
        draw_text(rgb, width, img.height, img.width + 4 * scale + bar, ty, buf, scale, white);
        for (int x = img.width + 2 * scale; x < img.width + 2 * scale + bar / 3; ++x)
            for (int dy = 0; dy < scale; ++dy)
                if (y + dy < img.height)
                    for (int c = 0; c < 3; ++c)
                        rgb[(size_t(y + dy) * width + x) * 3 + c] = black[c];
    }
    draw_text(rgb, width, img.height, img.width + 4 * scale + bar, img.height / 8 - 3 * scale,
              "cd/m2", scale, white);
    return rgb;
}

int legend_width(const Image& img) {
    const int scale = std::max(1, img.height / 240);
    return std::max(8, img.width / 32) + text_width("0.000e+00", scale) + 8 * scale;
}

}  // namespace

const Camera& find_camera(const Scene& scene, const std::string& name) {
    std::string names;
    for (const Camera& c : scene.cameras) {
        if (c.name == name) return c;
        names += (names.empty() ? "" : ", ") + c.name;
    }
    throw InputError(scene.source + ": cameras." + name + ": no such camera (the scene has: " +
                     (names.empty() ? std::string("none") : names) + ")");
}

int run_render(const CommonOptions& o, const RenderCommandOptions& r) {
    auto t0 = std::chrono::steady_clock::now();
    if (!r.luminance_range.empty()) {
        const double lo = r.luminance_range[0], hi = r.luminance_range.back();
        if (r.luminance_range.size() != 2 || !std::isfinite(lo) || !std::isfinite(hi) ||
            !(lo > 0) || !(lo < hi)) {
            char given[64];
            std::snprintf(given, sizeof given, "%g,%g", lo, hi);
            throw InputError(std::string("radsim: --luminance-range ") + given +
                             ": give MIN,MAX in cd/m² with 0 < MIN < MAX (the map is logarithmic)");
        }
    }
    if (!(r.noise == 0 || (r.noise > 0 && r.noise < 1)))
        throw InputError("radsim: --noise must be a relative error between 0 and 1 (0.02: 2%)");
    if (!(std::isfinite(r.exposure_key) && r.exposure_key >= 0))
        throw InputError("radsim: --exposure-key must be a luminance in cd/m² above 0");
    Scene scene = load_scene(o);
    const Camera* cam = &find_camera(scene, r.camera);
    if ((r.method == "light" || r.method == "bdpt" || r.method == "photon") && scene.sky)
        throw InputError(scene.source + ": sky: --method " + r.method +
                         " starts its light paths at the emitters and luminaires, not at the "
                         "sky; render daylight with --method path or gather");
    if ((r.method == "light" || r.method == "bdpt" || r.method == "photon") && scene.diffusing())
        throw InputError(scene.source + ": --method " + r.method +
                         " does not yet carry light through diffusing glazing; render it with "
                         "--method path, gather or radiosity");
    std::string out = o.out.empty() ? "radsim-out/" + scene.name : o.out;
    make_output_dir(out);

    RenderOptions ro;
    ro.seed = scene.settings.seed;
    ro.russian_roulette = !r.no_russian_roulette;
    ro.power_light_selection = r.light_selection == "power";
    ro.spp = r.spp > 0 ? r.spp : default_spp(r.method);
    if (r.photons > 0) ro.photons = size_t(r.photons);
    ro.progress = [](size_t done, size_t total) {
        ProgressState& p = progress();
        p.total.store(total);
        p.done.store(done);
    };
    Image img;
    RenderStats stats;
    RunResult run;
    std::vector<std::string> reused;  // "solution": rendered from a stored solve
    ViewProbe probe;
    ProgressiveResult noise;
    nlohmann::json photon_report;  // the photon map (--method photon)
    {
        ProgressDisplay display(!o.quiet);
        if (r.method == "path" || r.method == "light" || r.method == "bdpt" ||
            r.method == "photon") {
            MeshingOptions mo;
            const Scene used = repaired_scene(scene, scene.settings, run);
            run.patch_size = uniform_patch_area(used, scene.settings);  // as the pipeline's
            mo.max_patch_area = run.patch_size.area;
            run.mesh = mesh_scene(used, mo, &run.mesh_stats);
            run.geometry = std::make_unique<SceneGeometry>(run.mesh);
        } else if (!scene.settings.fix_orientation &&
                   read_stored_solution(
                       (o.cache.empty() ? out : o.cache) + "/" + kStoredSolutionFile,
                       solution_key(scene, scene.settings), run)) {
            // A solve of this scene and these settings into `out` (or the
            // --cache directory) left its answer.
            reused.push_back("solution");
        } else {
            RunOptions po;
            po.settings = scene.settings;
            po.memory_limit = o.memory_limit;
            po.compute_sensors = false;
            run_pipeline(scene, po, run);
            // Kept for the next render (another camera) from the same cache.
            if (!o.cache.empty() && !scene.settings.fix_orientation) {
                make_output_dir(o.cache);
                write_file_atomic(o.cache + "/" + kStoredSolutionFile,
                                  stored_solution_data(solution_key(scene, scene.settings), run));
            }
        }
        check_stop();
        // The luminaires light the views as they light the patches (the
        // pipeline made them for the gather; the path tracer's own run has none yet).
        if (!scene.luminaires.empty() && !run.point_lights)
            run.point_lights = std::make_unique<PointLights>(scene.luminaires, *run.geometry);
        ro.luminaires = run.point_lights.get();
        if (scene.sky && !run.sky) run.sky = std::make_unique<Sky>(*scene.sky);
        ro.sky = run.sky.get();
        probe = probe_view(*run.geometry, *cam);
        progress_begin("render", 1,
                       r.method == "light"  ? "path blocks"
                       : r.method == "bdpt" ? "pixel blocks"
                                            : "tiles");
        // Photon mapping: one map for every pass (the passes' samples change
        // the gather rays, not the map).
        std::unique_ptr<PhotonMapper> photons;
        if (r.method == "photon") {
            progress_begin("photons", 1, "maps");
            photons = std::make_unique<PhotonMapper>(*run.geometry, ro);
            progress_begin("render", 1, "tiles");
        }
        const RenderPass pass = [&](const RenderOptions& po, RenderStats* st, Image* var) {
            if (r.method == "path") return render_path(*run.geometry, *cam, po, st, var);
            if (r.method == "light") return render_light(*run.geometry, *cam, po, st, var);
            if (r.method == "bdpt") return render_bidirectional(*run.geometry, *cam, po, st, var);
            if (r.method == "photon") return photons->render(*cam, po, st, var);
            return render_gather(*run.geometry, *cam, run.solution.radiosity, po,
                                 r.method == "gather", st, var);
        };
        // Without --noise one pass of --spp; with it, passes until the noise is met.
        img = render_progressive(pass, ro, r.noise > 0 ? r.noise : HUGE_VAL,
                                 r.noise > 0 ? std::max(r.max_spp, ro.spp) : ro.spp, &stats,
                                 nullptr, &noise);
        ro.spp = noise.spp;
        if (photons) {
            stats.rays += photons->stats().rays;
            stats.seconds += photons->stats().seconds;
            photon_report = {{"paths", photons->stats().paths},
                             {"stored", photons->stats().photons},
                             {"nearest", ro.photon_lookup},
                             {"seconds", photons->stats().seconds}};
        }
    }
    check_stop();
    double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    double mean = 0;
    for (const Rgb& p : img.pixels) mean += luminance_y(p);
    mean /= std::max<size_t>(1, img.pixels.size());
    nlohmann::json rep = {{"scene", scene.name},
                          {"camera", cam->name},
                          {"method", r.method},
                          {"width", img.width},
                          {"height", img.height},
                          {"spp", ro.spp},
                          {"russian_roulette", ro.russian_roulette},
                          {"light_selection", r.light_selection},
                          {"samples", stats.samples},
                          {"rays", stats.rays},
                          {"render_s", stats.seconds},
                          {"total_s", total},
                          {"samples_per_s", stats.seconds > 0 ? stats.samples / stats.seconds : 0},
                          {"mean_luminance_cd_m2", kLuminousEfficacy * mean},
                          {"invalid_samples", stats.invalid_samples}};
    // The noise estimate (solvers/views/progressive.h), and the target.
    rep["noise"] = {{"estimate", noise.noise >= 0 ? nlohmann::json(noise.noise) : nullptr},
                    {"statistic", "95th percentile of the pixels' relative standard error"},
                    {"passes", noise.passes}};
    if (r.noise > 0) {
        rep["noise"]["target"] = r.noise;
        rep["noise"]["met"] = noise.met;
        rep["noise"]["max_spp"] = std::max(r.max_spp, ro.spp);
    }
    if (!photon_report.is_null()) rep["photon_map"] = photon_report;
    rep["view"] = view_report(scene, probe);
    rep["reused"] = reused;
    if (run.repaired) rep["orientation"] = {{"repaired", repair_report(scene, run.repair)}};
    // The run rendered: the path tracer resolves rays_per_patch as the pipeline would.
    const bool own_mesh =
        r.method == "path" || r.method == "light" || r.method == "bdpt" || r.method == "photon";
    const int rays =
        own_mesh ? (scene.settings.rays_per_patch > 0
                        ? scene.settings.rays_per_patch
                        : effort_rays_per_patch(target_error(scene.settings), run.mesh.size()))
                 : run.ff.rays_per_patch;
    rep["run"] = {
        {"fingerprint", run_fingerprint(run.mesh, scene.settings, rays,
                                        own_mesh ? scene.settings.matrix_free : run.matrix_free,
                                        scene.luminaires, scene.sky ? &*scene.sky : nullptr)},
        {"finished", utc_now()}};
    // The images are one set, whole or absent, like a solve's outputs.
    OutputSet files(out);
    files.write(cam->name + ".pfm", pfm_data(img));
    files.write(cam->name + ".exr", exr_data(img));
    files.write(cam->name + ".png",
                png_data(img.width, img.height, tone_map(img, r.exposure, r.exposure_key)));
    if (r.exposure_key > 0) rep["exposure_key_cd_m2"] = r.exposure_key;
    if (r.false_colour || !r.luminance_range.empty()) {
        double lo, hi;
        std::vector<uint8_t> map = luminance_map(img, r.luminance_range, lo, hi);
        files.write(cam->name + "_luminance.png",
                    png_data(img.width + legend_width(img), img.height, map));
        rep["false_colour_cd_m2"] = {
            {"min", lo}, {"max", hi}, {"scale", "log"}, {"fixed", !r.luminance_range.empty()}};
    }
    files.write(cam->name + "_render.json", rep.dump(2) + "\n");
    check_stop();
    files.commit({cam->name + "_luminance.png"});  // an earlier render's map is not of this one
    write_html_report(out);  // refreshes the page of an earlier solve in the same directory
    if (run.repaired) print_repair(scene, run.repair);
    warn_view(scene, *cam, probe);
    if (r.noise > 0 && !noise.met)
        std::fprintf(stderr,
                     "radsim: warning: camera '%s': noise %.2g%% after %d spp, above --noise "
                     "%.2g%%: raise --max-spp (now %d) for a cleaner image\n",
                     cam->name.c_str(), 100 * noise.noise, noise.spp, 100 * r.noise, noise.spp);
    char noise_buf[32];
    std::snprintf(noise_buf, sizeof noise_buf, "%.2g%%", 100 * noise.noise);
    const std::string noise_text = noise.noise >= 0 ? noise_buf : "not estimated (1 spp)";
    if (!o.quiet)
        std::printf(
            "radsim render: %s camera %s, %s, %dx%d at %d spp: %.2f s render (%.3g samples/s), "
            "mean %.4g cd/m², noise %s\n"
            "  wrote %s/%s.{exr,pfm,png}\n",
            scene.name.c_str(), cam->name.c_str(), r.method.c_str(), img.width, img.height, ro.spp,
            stats.seconds, stats.seconds > 0 ? stats.samples / stats.seconds : 0.0,
            kLuminousEfficacy * mean, noise_text.c_str(), out.c_str(), cam->name.c_str());
    return 0;
}

}  // namespace radsim
