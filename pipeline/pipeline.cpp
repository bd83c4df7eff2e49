#include "pipeline/pipeline.h"

#include <chrono>
#include <optional>

#include "pipeline/checkpoint.h"
#include "core/error.h"
#include "pipeline/effort.h"

namespace radsim {

namespace {
double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run_sensors(const Scene& scene, const RunOptions& opt, RunResult& r) {
    auto t = std::chrono::steady_clock::now();
    if (opt.compute_sensors) {
        SensorOptions sopt;
        effort_sensor_gather(opt.settings.tolerance, sopt);
        if (opt.settings.sensor_rays > 0)  // asked for: exactly that many
            sopt.gather_rays = sopt.max_gather_rays = opt.settings.sensor_rays;
        sopt.seed = opt.settings.seed;
        r.sensors = compute_sensors(*r.geometry, scene.sensor_sets, r.solution.radiosity, sopt, &r.rays);
    }
    r.timings.push_back({"sensors", since(t)});
}
}  // namespace

void run_pipeline(const Scene& scene, const RunOptions& opt, RunResult& r) {
    auto t = std::chrono::steady_clock::now();
    MeshingOptions mo;
    mo.max_patch_area = opt.settings.max_patch_area;
    // Estimate the patch count before meshing so a hopeless request fails fast.
    double expected = scene.total_area() / mo.max_patch_area;
    if (opt.memory_limit > 0 && expected * 400 > opt.memory_limit)
        throw LimitError("about " + std::to_string(size_t(expected)) + " patches would not fit in the memory limit (" +
                         std::to_string(size_t(opt.memory_limit / 1e6)) + " MB): raise --max-patch-area or --memory-limit");
    r.mesh = mesh_scene(scene, mo, &r.mesh_stats);
    r.timings.push_back({"mesh", since(t)});
    check_stop();

    t = std::chrono::steady_clock::now();
    r.geometry = std::make_unique<SceneGeometry>(r.mesh);
    r.timings.push_back({"accelerator", since(t)});

    t = std::chrono::steady_clock::now();
    FormFactorOptions fo;
    fo.rays_per_patch = opt.settings.rays_per_patch > 0 ? opt.settings.rays_per_patch
                                                        : effort_rays_per_patch(opt.settings.tolerance, r.mesh.size());
    fo.seed = opt.settings.seed;
    fo.memory_limit = opt.memory_limit;
    const int rays = fo.rays_per_patch;
    size_t emitting = 0;
    for (const Rgb& e : r.mesh.exitance) emitting += !e.is_zero();
    bool fits = opt.memory_limit <= 0 ||
                estimate_form_factor_bytes(r.mesh.size(), rays, emitting, opt.settings.solver == "bicgstab") <=
                    opt.memory_limit;
    if (opt.settings.matrix_free || !fits) {
        // The matrix would not fit (or was not wanted): shoot with rows computed on demand.
        r.matrix_free = true;
        MatrixFreeOptions mf;
        mf.rays_per_shot = rays;
        mf.seed = opt.settings.seed;
        mf.tolerance = opt.settings.tolerance;
        mf.balance_tolerance = opt.balance_tolerance;
        mf.max_sweeps = opt.settings.max_iterations;
        MatrixFreeResult res = solve_matrix_free(*r.geometry, mf);
        r.rays += res.rays;
        r.solution = std::move(res.solution);
        r.energy = res.energy;
        r.ff.rays_per_patch = rays;
        r.timings.push_back({"form_factors", 0.0});
        r.timings.push_back({"solve", since(t)});
        check_stop();
        run_sensors(scene, opt, r);
        return;
    }
    r.ff = compute_form_factors(*r.geometry, fo);
    r.rays += r.ff.rays;
    r.timings.push_back({"form_factors", since(t)});
    check_stop();

    t = std::chrono::steady_clock::now();
    SolveOptions so;
    so.method = opt.settings.solver;
    so.tolerance = opt.settings.tolerance;
    so.balance_tolerance = opt.balance_tolerance;
    so.max_iterations = opt.settings.max_iterations;
    std::optional<SolverState> resume;
    if (!opt.checkpoint.empty()) {
        Settings used = opt.settings;
        used.rays_per_patch = r.ff.rays_per_patch;  // as resolved from the tolerance
        uint64_t fp = checkpoint_fingerprint(r.mesh, used);
        resume = read_checkpoint(opt.checkpoint, fp);
        if (resume) {
            if (resume->method != so.method)
                throw InputError(opt.checkpoint + ": the checkpoint was written by solver '" + resume->method +
                                 "'; resume with --solver " + resume->method);
            so.resume = &*resume;
        }
        std::string path = opt.checkpoint;
        so.checkpoint = [path, fp](const SolverState& st) { write_checkpoint(path, fp, st); };
    }
    r.solution = solve_radiosity(r.mesh, r.ff, so);
    r.timings.push_back({"solve", since(t)});
    // Adaptive subdivision: split where neighbours differ, recompute, solve again.
    for (int pass = 0; pass < opt.settings.refine_passes; ++pass) {
        check_stop();
        t = std::chrono::steady_clock::now();
        RefineOptions ro;
        ro.threshold = opt.settings.refine_threshold;
        ro.min_area = opt.settings.max_patch_area / 64;
        RefineStats rs;
        PatchMesh finer = refine_patches(r.mesh, r.solution.radiosity, ro, &rs);
        r.refine_stats.push_back(rs);
        if (rs.split_edges == 0) break;
        r.geometry.reset();
        r.mesh = std::move(finer);
        r.geometry = std::make_unique<SceneGeometry>(r.mesh);
        r.ff = compute_form_factors(*r.geometry, fo);
        r.rays += r.ff.rays;
        so.resume = nullptr;
        so.checkpoint = nullptr;
        r.solution = solve_radiosity(r.mesh, r.ff, so);
        r.timings.push_back({"refine_" + std::to_string(pass + 1), since(t)});
    }
    r.energy = energy_balance(r.mesh, r.ff, r.solution.radiosity, r.solution.irradiance);
    check_stop();

    run_sensors(scene, opt, r);
}

}  // namespace radsim
