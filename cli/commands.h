// The subcommands of the `radsim` program (interface.md, "The command line").
#pragma once
#include <string>
#include <vector>

#include "core/patches.h"
#include "core/scene.h"

namespace radsim {

struct CommonOptions {
    std::string scene;  // empty: the bundled Cornell box
    std::string out;    // empty: ./radsim-out/<scene name>
    bool quiet = false, matrix_free = false, fix_orientation = false;
    bool no_error_estimate = false;  // solve: skip the sensors' error estimate
    double memory_limit = 0;
    std::string checkpoint;
    std::string cache;  // --cache DIR: where solution.radsim is kept and found (empty: the output
                        // directory)
    // Command-line values that override the scene's settings (set flags only).
    std::string solver, mesh;
    double tolerance = 0, max_patch_area = 0;
    long long seed = -1;
    int threads = -1, rays_per_patch = 0, sensor_rays = 0, refine = -1;
};

struct RenderCommandOptions {
    std::string camera, method = "gather";
    int spp = 0;
    bool no_russian_roulette = false;
    std::string light_selection = "power";
    double exposure = 0;
    double exposure_key = 0;  // cd/m² shown as middle grey in every image; 0: the image's own
    bool false_colour = false;
    std::vector<double> luminance_range;  // the false-colour map's ends, cd/m²; empty: automatic
    double noise = 0;    // --noise: render passes until the image's noise is below it; 0: one pass
    int max_spp = 4096;  // --max-spp: the samples per pixel --noise may spend
    double photons = 0;  // --photons: photon paths for --method photon (0: RenderOptions' default)
};

Scene load_scene(const CommonOptions& o);  // reads the scene and applies the command-line settings
// The command line's settings on a scene read (its warnings printed); throws
// InputError for a bad --solver or --mesh, or a patch count no machine holds.
void apply_options(const CommonOptions& o, Scene& scene);
int run_solve(const CommonOptions& o);
int run_render(const CommonOptions& o, const RenderCommandOptions& r);
// The scene's camera of that name; an InputError naming the file and the
// cameras it has otherwise (`radsim render` and the Python module's render).
const Camera& find_camera(const Scene& scene, const std::string& name);
// Samples per pixel when none are asked for: 64 for path tracing, 16 for
// the gather, light tracing (paths per pixel) and bidirectional paths.
inline int default_spp(const std::string& method) { return method == "path" ? 64 : 16; }

// The run a solve or a render belongs to (report.json and <camera>_render.json,
// "run"): checkpoint_fingerprint (pipeline/checkpoint.h) of the mesh, the seed
// and rays_per_patch as the pipeline resolved it, mixed with every other
// setting that changes the answer (solver, tolerance, max_iterations,
// sensor_rays, refinement, and whether the matrix was stored) and the
// luminaires, in 16 hex digits.
std::string run_fingerprint(const PatchMesh& mesh, const Settings& settings, int rays_per_patch,
                            bool matrix_free, const std::vector<Luminaire>& luminaires,
                            const SkySettings* sky = nullptr);
std::string utc_now();  // "2026-01-31T12:00:00Z"

}  // namespace radsim
