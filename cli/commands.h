// The subcommands of the `radsim` program (interface.md, "The command line").
#pragma once
#include <string>
#include <vector>

#include "core/scene.h"

namespace radsim {

struct CommonOptions {
    std::string scene;  // empty: the bundled Cornell box
    std::string out;    // empty: ./radsim-out/<scene name>
    bool quiet = false, matrix_free = false;
    double memory_limit = 0;
    std::string checkpoint;
    // Command-line values that override the scene's settings (set flags only).
    std::string solver;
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
    bool false_colour = false;
};

std::string bundled_scene_path();
Scene load_scene(const CommonOptions& o);  // reads the scene and applies the command-line settings
int run_solve(const CommonOptions& o);
int run_render(const CommonOptions& o, const RenderCommandOptions& r);
struct BenchOptions {
    std::string what = "all";  // solvers | views | switches | effort | scaling | all
    std::string out = "bench-out";
    std::string radiance;      // directory of Radiance's binaries (rtrace, oconv) for `effort`
    std::vector<std::string> scenes;  // bundled scenes for `effort` and `scaling` (empty: their defaults)
    double tolerance = 0;      // `switches`: run at this --tolerance instead of each scene's (0: the scene's)
};
// `radsim bench WHAT`: tables to stdout and OUT/*.csv, charts OUT/*.png.
int run_bench(const BenchOptions& b);

}  // namespace radsim
