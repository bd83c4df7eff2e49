#include "pipeline/pipeline.h"

#include <chrono>
#include <cstdio>
#include <optional>

#include "core/error.h"
#include "core/photometry.h"
#include "pipeline/checkpoint.h"
#include "pipeline/effort.h"
#include "pipeline/reuse.h"
#include "solvers/hierarchical/mean_free_path.h"
#include "solvers/lights/sky_light.h"

namespace radsim {

namespace {
double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string mb(double bytes) { return std::to_string(int64_t(bytes / 1e6)); }

// Bytes the stored form factors of `mesh` may need (estimate_form_factor_bytes).
double matrix_bytes(const PatchMesh& mesh, int rays, bool krylov) {
    size_t emitting = 0;
    for (const Rgb& e : mesh.exitance) emitting += !e.is_zero();
    return estimate_form_factor_bytes(mesh.size(), rays, emitting, krylov);
}

// Without the stored matrix radsim can only shoot: what needs the matrix is
// refused rather than silently ignored. `why_not` is empty when
// --matrix-free (or the scene's "matrix_free") asked for it, else why it
// does not fit.
void refuse_without_matrix(const RunOptions& opt, const std::string& why_not) {
    const std::string because = why_not.empty() ? "matrix_free was asked for"
                                                : "the form-factor matrix would need " + why_not;
    const std::string fix =
        why_not.empty() ? "drop --matrix-free" : "raise --memory-limit or --max-patch-area";
    auto refuse = [&](const std::string& what, const std::string& or_else) {
        throw InputError("radsim: " + what + " needs the stored form-factor matrix, but " +
                         because + ": " + fix + ", or " + or_else);
    };
    if (opt.settings.refine_passes > 0) refuse("--refine", "solve without refinement");
    if (!opt.checkpoint.empty()) refuse("--checkpoint", "solve without a checkpoint");
    if (opt.settings.solver != SolverMethod::Shooting)
        refuse(std::string("--solver ") + solver_name(opt.settings.solver),
               "use --solver shooting");
}

void run_sensors(const Scene& scene, const RunOptions& opt, RunResult& r,
                 const SceneGeometry* emitters = nullptr) {
    auto t = std::chrono::steady_clock::now();
    if (opt.compute_sensors) {
        SensorOptions sopt;
        effort_sensor_gather(target_error(opt.settings), sopt);
        if (opt.settings.sensor_rays > 0)  // asked for: exactly that many
            sopt.gather_rays = sopt.max_gather_rays = opt.settings.sensor_rays;
        sopt.seed = opt.settings.seed;
        r.sensor_options = sopt;
        r.sensors = compute_sensors(*r.geometry, scene.sensor_sets, r.solution.radiosity, sopt,
                                    &r.rays, r.point_lights.get(), r.sky.get(), emitters);
        // Points that see mostly the back of a suspect (wound the wrong way)
        // material are in the room, not inside a solid.
        std::vector<char> suspect(scene.materials.size(), 0);
        for (const MaterialOrientation& m : r.orientation.materials)
            if (m.suspect) suspect[size_t(m.material)] = 1;
        attribute_back_faces(r.sensors, suspect);
    }
    r.timings.push_back({"sensors", since(t)});
}

// The physical balance with the luminaires: `eb` was taken on the solve's
// emission E + rho H_lum (their first shot, reflected), so their flux
// replaces that reflected part in `emitted`, what the patches absorbed of
// it joins `absorbed`, and what left joins `escaped`.
void add_luminaire_shot(EnergyBalance& eb, const PatchMesh& m, const LuminaireShot& shot) {
    double reflected = 0;  // sum A mean(rho + tau_diffuse) H_lum, grey W
    for (size_t i = 0; i < m.size(); ++i) {
        Rgb sent = m.reflectance[i];
        if (m.diffuses(i)) {
            sent += m.diffuse_transmittance[i];
            eb.diffused += m.area[i] * (m.diffuse_transmittance[i] * shot.irradiance[i]).sum() / 3;
        }
        reflected += m.area[i] * (sent * shot.irradiance[i]).sum() / 3;
    }
    eb.emitted += shot.emitted - reflected;
    eb.absorbed += shot.front - shot.transmitted - reflected + shot.back;
    eb.transmitted += shot.transmitted;
    eb.escaped += shot.escaped;
    eb.escaped_rays += shot.escaped_rays;
    eb.rel_error =
        eb.emitted > 0 ? std::fabs(eb.emitted - eb.absorbed - eb.escaped) / eb.emitted : 0;
    if (std::fabs(eb.escaped) <= 1e-6 * eb.emitted) eb.escaped = 0;
}
}  // namespace

namespace {

// Patches of at most (diagonal / 10)²: the trial mesh of the default patch
// size and the hierarchy's input elements start from it.
MeshingOptions trial_meshing(const Scene& scene) {
    Box3 box;
    for (const InputPolygon& p : scene.polygons)
        for (const Vec3& v : p.vertices) box.extend(v);
    const double diag = box.empty() ? 1.0 : length(box.hi - box.lo);
    MeshingOptions mo;
    mo.max_patch_area = std::max(diag * diag / 100, 1e-12);
    return mo;
}

}  // namespace

PatchSize uniform_patch_area(const Scene& scene, const Settings& st) {
    PatchSize ps;
    ps.area = st.max_patch_area;
    if (st.max_patch_area_given) return ps;
    ps.from_scene = true;
    // A trial mesh of edges about a tenth of the scene to measure it on.
    MeshingOptions mo = trial_meshing(scene);
    const double diag = 10 * std::sqrt(mo.max_patch_area);
    mo.warn = false;  // the real mesh warns
    const PatchMesh coarse = mesh_scene(scene, mo);
    if (coarse.size() == 0) return ps;
    // Along the light where there is light (light_free_path: no rays inside
    // solids), else by area over the surfaces.
    const SceneGeometry geo(coarse);
    ps.mean_free_path = light_free_path(geo, scene.luminaires, 16384, st.seed);
    if (!(ps.mean_free_path > 0)) ps.mean_free_path = mean_free_path(geo, 16384, st.seed);
    const double edge = ps.mean_free_path > 0 ? ps.mean_free_path / kEdgesPerFreePath : diag / 30;
    ps.area = std::max(edge * edge, 1e-12);
    // The patches that an area a makes, predicted from the trial mesh: each
    // region at least as many as it has there (its shape's minimum: a window
    // frame is thin at any patch size), else twice its area over a (Delaunay
    // refinement to an area bound makes triangles of about half the bound:
    // 1.65x on the Cornell box). Coarser by a quarter until the prediction
    // fits the budget.
    std::vector<double> region_area;
    std::vector<size_t> region_patches;
    for (size_t i = 0; i < coarse.size(); ++i) {
        const size_t g = size_t(coarse.region[i]);
        if (g >= region_area.size()) region_area.resize(g + 1, 0), region_patches.resize(g + 1, 0);
        region_area[g] += coarse.area[i];
        ++region_patches[g];
    }
    auto predicted = [&](double a) {
        double n = 0;
        for (size_t g = 0; g < region_area.size(); ++g)
            n += std::max(double(region_patches[g]), 2 * region_area[g] / a);
        return n;
    };
    // The budget is over the patches the shapes need anyway (their minimum):
    // a model of a thousand small furnishings still gets room-sized surfaces
    // meshed for their light.
    double minimum = 0;
    for (size_t n : region_patches) minimum += double(n);
    while (predicted(ps.area) > minimum + kPatchBudget && ps.area < mo.max_patch_area) {
        ps.area *= 1.25;
        ps.budget = true;
    }
    return ps;
}

// The hierarchy's first shot (the luminaires' and the sky's direct light on
// its leaves) into the run: r.luminaires and r.sky_shot as the uniform mesh
// holds them, the direct light added to the leaves' irradiance, and the
// balance with the luminaires' flux and the sky's light in place of their
// reflected part, its escape still measured by rays: the leaves' coverage
// rays for what the surfaces send, the luminaires' fate rays for theirs.
void add_hierarchy_shot(const PointLights* lights, uint64_t seed, HierarchicalResult& h,
                        RunResult& r) {
    LuminaireShot& shot = h.luminaires;
    double flux = 0, out_through_glass = 0;
    if (lights)
        for (size_t l = 0; l < lights->size(); ++l) {
            const double watts = lights->luminaires()[l].lumens() / kLuminousEfficacy;
            flux += watts;
            const PointLights::Fate f = lights->fate(l, seed, 65536, &shot.rays);
            if (f.all > 0) shot.escaped_rays += watts * f.missed / f.all;
            if (f.all > 0) out_through_glass += watts * f.missed_glazed / f.all;
        }
    // What crossed a pane landed on it too: the flux taken is the rest.
    const double lum_taken =
        shot.front - h.sky.front + shot.back - h.sky.back - (shot.transmitted - h.sky.transmitted);
    shot.emitted = flux + h.sky.emitted;
    shot.escaped = std::max(0.0, flux - lum_taken);
    shot.excess = std::max(0.0, lum_taken - flux);
    // sum A (rho + tau_diffuse) H_direct, which the hierarchy's balance took as emission
    const PatchMesh& m = h.leaves;
    double sent = 0;
    for (size_t i = 0; i < m.size(); ++i) {
        Rgb on = m.reflectance[i];
        if (m.diffuses(i)) {
            on += m.diffuse_transmittance[i];
            h.energy.diffused +=
                m.area[i] * (m.diffuse_transmittance[i] * shot.irradiance[i]).sum() / 3;
        }
        sent += m.area[i] * (on * shot.irradiance[i]).sum() / 3;
    }
    EnergyBalance& eb = h.energy;
    eb.emitted += shot.emitted - sent;
    // The panes' direct light holds what crossed them: landed beyond
    // (transmitted) or, for the luminaires' light, left through them.
    eb.absorbed += shot.front + shot.back - sent - shot.transmitted - out_through_glass;
    eb.transmitted += shot.transmitted;
    eb.escaped_rays += shot.escaped_rays;
    eb.escaped = std::max(0.0, eb.emitted - eb.absorbed);
    eb.excess = std::max(0.0, eb.absorbed - eb.emitted);
    eb.rel_error =
        eb.emitted > 0
            ? std::fabs(eb.emitted - eb.absorbed - eb.escaped_rays - h.stats.back_W) / eb.emitted
            : 0;
    for (size_t i = 0; i < h.leaves.size(); ++i) h.solution.irradiance[i] += shot.irradiance[i];
    r.rays += shot.rays;
    r.luminaires = std::move(shot);
    r.sky_shot = h.sky;
}

// Hierarchical radiosity (solvers/hierarchical/): the input elements are a
// coarse mesh, its edges a tenth of the scene's size or a quarter of its mean
// free path, whichever is smaller (under max_patch_area when it is given):
// a building of many rooms starts from the elements one of its rooms would,
// and so refines each room as that room alone. The hierarchy refines them to
// the tolerance; its leaves are the patches the sensors and the writers read.
void run_hierarchical(const Scene& scene, const RunOptions& opt, RunResult& r) {
    const Settings& st = opt.settings;
    auto refuse = [](const std::string& what) {
        throw InputError("radsim: " + what +
                         " is for a uniform mesh (--mesh uniform); a "
                         "hierarchical mesh refines itself to the tolerance: drop it");
    };
    if (st.refine_passes > 0) refuse("--refine");
    if (!opt.checkpoint.empty()) refuse("--checkpoint");
    if (st.matrix_free) refuse("--matrix-free");
    auto t = std::chrono::steady_clock::now();
    MeshingOptions mo = trial_meshing(scene);
    if (st.max_patch_area_given) mo.max_patch_area = std::min(mo.max_patch_area, st.max_patch_area);
    PatchMesh coarse = mesh_scene(scene, mo, &r.mesh_stats);
    double free_path = 0;
    {
        free_path = mean_free_path(SceneGeometry(coarse), 4096, st.seed);
        const double edge = free_path / 4;
        if (edge > 0 && edge * edge < mo.max_patch_area) {
            mo.max_patch_area = edge * edge;
            check_stop();
            coarse = mesh_scene(scene, mo, &r.mesh_stats);
        }
    }
    r.timings.push_back({"mesh", since(t)});
    check_stop();
    t = std::chrono::steady_clock::now();
    HierarchicalResult h;
    // The input elements' geometry also gives the sensors their direct light
    // (compute_sensors: the lamps in a few patches rather than their leaves).
    const SceneGeometry coarse_geometry(coarse);
    {
        HierarchicalOptions ho;
        // The tolerance is the answer's target relative error (1% unless
        // given), not below 0.1% (kMinTarget: the links' Monte Carlo
        // visibility and the sensors' gather are not measured finer).
        ho.tolerance = std::max(target_error(st), kMinTarget) * opt.hierarchy_coarsening;
        ho.memory_limit = opt.memory_limit;
        ho.seed = st.seed;
        // Leaves no smaller than about a uniform mesh's patches at its
        // default: finer ones did not read closer to the references
        // (docs/performance.md, "Hierarchical mesh"). The free path here is
        // still measured by area over the surfaces (mean_free_path), where
        // uniform_patch_area measures it along the light (light_free_path):
        // with the latter's coarser leaves (0.292 m against 0.266 m on the
        // Cornell box) the hierarchy read 0.96% RMS, worst 3.4%, against
        // 0.70% and 1.9%; it needs its own tuning before it follows.
        // A max_patch_area given caps the leaves: the input elements are no
        // larger (above), and the resolution area no larger either. (Left
        // at 0 there, nothing ended a receiver's splits but the oracle: the
        // Cornell box at its 0.0005 m² had not finished after 200 s, against
        // 6 s without it.)
        if (free_path > 0) ho.resolution_area = std::pow(free_path / kEdgesPerFreePath, 2);
        if (st.max_patch_area_given)
            ho.resolution_area = ho.resolution_area > 0
                                     ? std::min(ho.resolution_area, st.max_patch_area)
                                     : st.max_patch_area;
        ho.resolution_area *= opt.hierarchy_coarsening * opt.hierarchy_coarsening;
        // The luminaires and the sky light the nodes (their first shot) on
        // the input elements' geometry.
        std::unique_ptr<PointLights> lights;
        if (!scene.luminaires.empty()) {
            lights = std::make_unique<PointLights>(scene.luminaires, coarse_geometry);
            ho.lights = lights.get();
        }
        if (scene.sky) {
            r.sky = std::make_unique<Sky>(*scene.sky);
            ho.sky = r.sky.get();
        }
        h = solve_hierarchical(coarse_geometry, ho);
        if (lights || scene.sky) add_hierarchy_shot(lights.get(), st.seed, h, r);
    }
    r.timings.push_back({"form_factors", h.stats.link_seconds});
    r.timings.push_back({"solve", h.stats.solve_seconds});
    r.hierarchical = true;
    r.hierarchy = h.stats;
    r.rays += h.stats.rays;
    r.mesh = std::move(h.leaves);
    r.solution = std::move(h.solution);
    r.energy = h.energy;
    t = std::chrono::steady_clock::now();
    r.geometry = std::make_unique<SceneGeometry>(r.mesh);
    if (!scene.luminaires.empty())
        r.point_lights = std::make_unique<PointLights>(scene.luminaires, *r.geometry);
    r.timings.push_back({"accelerator", since(t)});
    check_stop();
    run_sensors(scene, opt, r, &coarse_geometry);
}

namespace {
void run_uniform(const Scene& scene, const RunOptions& opt, RunResult& r);
}  // namespace

Scene repaired_scene(const Scene& scene, const Settings& settings, RunResult& r) {
    Scene fixed = scene;
    if (!settings.fix_orientation) return fixed;
    r.repair = repair_orientation(fixed, settings.seed);
    r.repaired = true;
    r.rays += r.repair.rays;
    r.timings.push_back({"orientation_repair", r.repair.seconds});
    return fixed;
}

void run_pipeline(const Scene& scene, const RunOptions& opt, RunResult& r) {
    if (opt.settings.fix_orientation) {
        // Repaired before meshing; the rest of the run is the ordinary one.
        const Scene fixed = repaired_scene(scene, opt.settings, r);
        RunOptions rest = opt;
        rest.settings.fix_orientation = false;
        run_pipeline(fixed, rest, r);
        return;
    }
    if (opt.settings.hierarchical)
        run_hierarchical(scene, opt, r);
    else
        run_uniform(scene, opt, r);
    // The sensors' error, and finer patches until it meets the tolerance
    // (error_estimate.h; with RunOptions::estimate_error).
    estimate_sensor_error(scene, opt, r);
    refine_to_target(scene, opt, r);
}

namespace {

// The uniform mesh: patches of uniform_patch_area, the form factors stored
// (or rows on demand where they do not fit), the solve, the sensors.
void run_uniform(const Scene& scene, const RunOptions& opt, RunResult& r) {
    auto t = std::chrono::steady_clock::now();
    ReuseCache* cache =
        opt.settings.refine_passes == 0 && opt.checkpoint.empty() ? opt.reuse : nullptr;
    const uint64_t mkey = cache ? mesh_key(scene, opt.settings) : 0;
    if (cache && cache->mesh_key != mkey && opt.load_reuse) opt.load_reuse(mkey, *cache);
    if (cache && cache->mesh_key == mkey) {
        r.patch_size = cache->patch_size;
        r.mesh = cache->keep ? cache->mesh : std::move(cache->mesh);
        r.mesh_stats = cache->mesh_stats;
        // The mesher's warnings are about the scene: said again, as a fresh run says them.
        r.mesh_warnings = cache->mesh_warnings;
        for (const std::string& w : r.mesh_warnings) std::fputs(w.c_str(), stderr);
        refresh_materials(scene, r.mesh);
        r.reused.push_back("mesh");
    } else {
        MeshingOptions mo;
        r.patch_size = uniform_patch_area(scene, opt.settings);
        mo.max_patch_area = r.patch_size.area;
        // Estimate the patch count before meshing so a hopeless request fails fast.
        double expected = scene.total_area() / mo.max_patch_area;
        if (opt.memory_limit > 0 && expected * 400 > opt.memory_limit)
            throw LimitError("about " + std::to_string(size_t(expected)) +
                             " patches would not fit in the memory limit (" +
                             std::to_string(size_t(opt.memory_limit / 1e6)) +
                             " MB): raise --max-patch-area or --memory-limit");
        mo.warnings = &r.mesh_warnings;
        mo.warn = !opt.quiet_mesher;
        r.mesh = mesh_scene(scene, mo, &r.mesh_stats);
        if (cache && cache->keep) {
            *cache = ReuseCache{};
            cache->mesh_key = mkey;
            cache->mesh = r.mesh;
            cache->mesh_stats = r.mesh_stats;
            cache->mesh_warnings = r.mesh_warnings;
            cache->patch_size = r.patch_size;
        }
    }
    r.timings.push_back({"mesh", since(t)});
    check_stop();

    t = std::chrono::steady_clock::now();
    r.geometry = std::make_unique<SceneGeometry>(r.mesh);
    r.timings.push_back({"accelerator", since(t)});

    t = std::chrono::steady_clock::now();
    FormFactorOptions fo;
    fo.rays_per_patch = opt.settings.rays_per_patch > 0
                            ? opt.settings.rays_per_patch
                            : effort_rays_per_patch(target_error(opt.settings), r.mesh.size());
    fo.seed = opt.settings.seed;
    fo.memory_limit = opt.memory_limit;
    const int rays = fo.rays_per_patch;
    const bool krylov = opt.settings.solver == SolverMethod::BiCGSTAB;
    const double need = matrix_bytes(r.mesh, rays, krylov);
    const bool fits = opt.memory_limit <= 0 || need <= opt.memory_limit;
    // The luminaires' first shot: their direct light on every patch, which
    // the patches reflect as if they emitted it (B = E + rho (H_lum + F B));
    // the patches it lights start the form factors' waves with the emitters.
    // The sky's (sky_light.h) joins theirs.
    const bool shot = !scene.luminaires.empty() || scene.sky;
    // (Again on each refined mesh: the shot is per patch.)
    auto first_shot = [&] {
        r.point_lights.reset();
        r.luminaires = LuminaireShot{};
        if (!scene.luminaires.empty()) {
            r.point_lights = std::make_unique<PointLights>(scene.luminaires, *r.geometry);
            r.luminaires = r.point_lights->first_shot(opt.settings.seed);
        }
        if (scene.sky) {
            r.sky = std::make_unique<Sky>(*scene.sky);
            LuminaireShot sky_shot = sky_first_shot(*r.geometry, *r.sky, opt.settings.seed);
            add_shot(r.luminaires, sky_shot);
            sky_shot.irradiance = {};
            r.sky_shot = std::move(sky_shot);
        }
        r.rays += r.luminaires.rays;
        fo.lit.resize(r.mesh.size());
        for (size_t i = 0; i < r.mesh.size(); ++i)
            fo.lit[i] = !r.luminaires.irradiance[i].is_zero();
    };
    if (shot) {
        const auto t_lum = std::chrono::steady_clock::now();
        first_shot();
        r.timings.push_back({"luminaires", since(t_lum)});
        check_stop();
        t = std::chrono::steady_clock::now();
    }
    if (opt.settings.matrix_free || !fits) {
        refuse_without_matrix(
            opt,
            fits ? "" : mb(need) + " MB over the memory limit of " + mb(opt.memory_limit) + " MB");
        // The matrix would not fit (or was not wanted): shoot with rows computed on demand.
        r.matrix_free = true;
        MatrixFreeOptions mf;
        mf.rays_per_shot = rays;
        mf.seed = opt.settings.seed;
        mf.tolerance = solver_residual(target_error(opt.settings));
        mf.balance_tolerance = opt.balance_tolerance;
        mf.max_sweeps = opt.settings.max_iterations;
        if (shot) mf.shot = &r.luminaires;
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
    const uint64_t fkey = cache ? form_factor_key(mkey, r.mesh, fo) : 0;
    r.mesh_key = mkey;
    r.ff_key = fkey;
    if (cache && cache->ff_key == fkey) {
        r.ff = cache->keep ? cache->ff.copy() : std::move(cache->ff);
        r.reused.push_back("form_factors");
    } else {
        r.ff = compute_form_factors(*r.geometry, fo);
        r.rays += r.ff.rays;
        if (cache && cache->keep) {
            cache->ff = r.ff.copy();
            cache->ff_key = fkey;
        }
    }
    r.timings.push_back({"form_factors", since(t)});
    check_stop();
    // The first shot, reflected, joins the patches' own exitance in the solve.
    std::vector<Rgb> own_exitance;
    auto shoot_in = [&] {
        own_exitance = r.mesh.exitance;
        for (size_t i = 0; i < r.mesh.size(); ++i) {
            r.mesh.exitance[i] += r.mesh.reflectance[i] * r.luminaires.irradiance[i];
            // Diffusing glazing sends it on from the other face.
            if (r.mesh.diffuses(i))
                r.mesh.exitance[size_t(r.mesh.twin[i])] +=
                    r.mesh.diffuse_transmittance[i] * r.luminaires.irradiance[i];
        }
    };
    if (shot) shoot_in();

    t = std::chrono::steady_clock::now();
    SolveOptions so;
    so.method = opt.settings.solver;
    so.tolerance = solver_residual(target_error(opt.settings));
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
                throw InputError(opt.checkpoint + ": the checkpoint was written by solver '" +
                                 solver_name(resume->method) + "'; resume with --solver " +
                                 solver_name(resume->method));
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
        ro.min_area = r.patch_size.area / 64;
        RefineStats rs;
        // The finer patches take their own exitance; their first shot is their own.
        if (shot) r.mesh.exitance = own_exitance;
        PatchMesh finer = refine_patches(r.mesh, r.solution.radiosity, ro, &rs);
        r.refine_stats.push_back(rs);
        if (rs.split_edges == 0) {
            if (shot) shoot_in();  // as it was: the energy balance below takes it out
            break;
        }
        // The finer mesh's matrix must fit as the first one did.
        const double finer_need = matrix_bytes(finer, rays, krylov);
        if (opt.memory_limit > 0 && finer_need > opt.memory_limit)
            throw LimitError("refinement pass " + std::to_string(pass + 1) + " makes " +
                             std::to_string(finer.size()) +
                             " patches, whose form-factor matrix needs about " + mb(finer_need) +
                             " MB, over the memory limit of " + mb(opt.memory_limit) +
                             " MB: lower --refine, raise --max-patch-area or raise --memory-limit");
        r.point_lights.reset();  // it refers to the geometry
        r.geometry.reset();
        r.mesh = std::move(finer);
        r.geometry = std::make_unique<SceneGeometry>(r.mesh);
        if (shot) {
            first_shot();
            shoot_in();
        }
        r.ff = compute_form_factors(*r.geometry, fo);
        r.rays += r.ff.rays;
        so.resume = nullptr;
        so.checkpoint = nullptr;
        r.solution = solve_radiosity(r.mesh, r.ff, so);
        r.timings.push_back({"refine_" + std::to_string(pass + 1), since(t)});
    }
    r.energy = energy_balance(r.mesh, r.ff, r.solution.radiosity, r.solution.irradiance);
    r.orientation = check_orientation(r.mesh, r.ff, r.solution);
    if (!own_exitance.empty()) {
        r.mesh.exitance = std::move(own_exitance);
        add_luminaire_shot(r.energy, r.mesh, r.luminaires);
        for (size_t i = 0; i < r.mesh.size(); ++i)
            r.solution.irradiance[i] += r.luminaires.irradiance[i];
    }
    check_stop();

    run_sensors(scene, opt, r);
}

}  // namespace

void adopt_run(const Scene& scene, RunResult& r, RunResult& next) {
    // The geometry refers to its mesh and the luminaires to the geometry:
    // both are built again on the adopted mesh.
    next.point_lights.reset();
    next.geometry.reset();
    r.point_lights.reset();
    r.geometry.reset();
    r.mesh = std::move(next.mesh);
    r.mesh_stats = next.mesh_stats;
    r.refine_stats = std::move(next.refine_stats);
    r.patch_size = next.patch_size;
    r.matrix_free = next.matrix_free;
    r.hierarchical = next.hierarchical;
    r.hierarchy = next.hierarchy;
    r.ff = std::move(next.ff);
    r.solution = std::move(next.solution);
    r.energy = next.energy;
    r.orientation = std::move(next.orientation);
    r.sky = std::move(next.sky);
    r.luminaires = std::move(next.luminaires);
    r.sky_shot = std::move(next.sky_shot);
    r.sensors = std::move(next.sensors);
    r.sensor_options = next.sensor_options;
    r.rays += next.rays;
    // What a later run could take is this run's first mesh, no longer r's.
    r.mesh_key = r.ff_key = 0;
    // The stages are the adopted run's (and r's orientation repair, done
    // once before both); what the runs before it took is the error estimate's.
    double before = 0;
    std::vector<std::pair<std::string, double>> kept;
    for (const auto& [stage, s] : r.timings)
        if (stage == "orientation_repair")
            kept.push_back({stage, s});
        else
            before += s;
    for (auto& stage : next.timings) kept.push_back(std::move(stage));
    r.timings = std::move(kept);
    r.timings.push_back({"error_estimate", before});
    r.geometry = std::make_unique<SceneGeometry>(r.mesh);
    if (!scene.luminaires.empty())
        r.point_lights = std::make_unique<PointLights>(scene.luminaires, *r.geometry);
}

}  // namespace radsim
