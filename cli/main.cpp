// radsim: radiosity lighting simulation for architecture. The command line
// of interface.md; exit statuses 0, 1, 2 (bad input), 3 (limit), 130/143.
// `radsim bench ...` runs the radsim-bench program beside this one.
#include <tbb/global_control.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/html_report.h"
#include "core/error.h"
#include "pipeline/exit_status.h"
#include "viewer/viewer.h"

#ifndef RADSIM_VERSION
#define RADSIM_VERSION "0.0.0"
#endif

namespace {

void add_common(CLI::App* c, radsim::CommonOptions& o, std::string& memory) {
    c->add_option("scene", o.scene, "scene file (JSON); default: the bundled Cornell box");
    c->add_option("--out", o.out, "output directory (default ./radsim-out/<scene name>)");
    c->add_option("--max-patch-area", o.max_patch_area, "largest patch area in m²")
        ->check(CLI::PositiveNumber);
    c->add_option("--mesh", o.mesh,
                  "uniform (patches of max_patch_area, stored form factors; the default) or "
                  "hierarchical (refined where the light needs it, to the tolerance)");
    c->add_option("--seed", o.seed, "random seed (same seed and threads: same output)")
        ->check(CLI::NonNegativeNumber);
    c->add_option("--threads", o.threads, "worker threads (0: all cores)")
        ->check(CLI::Range(0, 1024));
    c->add_option("--rays-per-patch", o.rays_per_patch,
                  "hemisphere rays per patch for the form factors")
        ->check(CLI::Range(1, 1 << 24));
    c->add_option("--sensor-rays", o.sensor_rays, "gather rays per sensor point")
        ->check(CLI::Range(1, 1 << 24));
    c->add_option("--refine", o.refine,
                  "adaptive subdivision passes where the radiosity varies (0-8)")
        ->check(CLI::Range(0, 8));
    c->add_option(
        "--memory-limit", memory,
        "stop with exit 3 beyond this many bytes (K, M, G suffixes; default: available memory)");
    c->add_option("--cache", o.cache,
                  "keep the solution for later renders in DIR, and take it from there "
                  "(default: the output directory)");
    c->add_flag("--fix-orientation", o.fix_orientation,
                "reverse the surfaces that face away from the light before meshing");
    c->add_flag("--quiet,-q", o.quiet, "no progress or summary");
}

// The directory of this program.
std::string self_dir(const char* argv0) {
    std::string self(4096, '\0');
    ssize_t len = ::readlink("/proc/self/exe", self.data(), self.size() - 1);
    std::string dir = len > 0 ? self.substr(0, size_t(len)) : std::string(argv0);
    return dir.find('/') == std::string::npos ? "." : dir.substr(0, dir.rfind('/'));
}

// `radsim study ARGS`: the Python module's studies (python/radsim/study.py)
// with the package built beside this program first on the path.
int exec_study(int argc, char** argv) {
    const std::string python_dir = self_dir(argv[0]) + "/../python";
    if (::access((python_dir + "/radsim/study.py").c_str(), R_OK) != 0) {
        std::fprintf(stderr,
                     "radsim: study: the Python module is not built (%s/radsim): build with "
                     "RADSIM_WITH_PYTHON=ON\n",
                     python_dir.c_str());
        return 1;
    }
    const char* old = std::getenv("PYTHONPATH");
    const std::string path = python_dir + (old && *old ? ":" + std::string(old) : "");
    ::setenv("PYTHONPATH", path.c_str(), 1);
    std::string python = "/usr/bin/python3", flag = "-m", module = "radsim", command = "study";
    std::vector<char*> args{python.data(), flag.data(), module.data(), command.data()};
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    ::execv(python.c_str(), args.data());
    std::fprintf(stderr, "radsim: study: cannot run %s: %s\n", python.c_str(),
                 std::strerror(errno));
    return 1;
}

// `radsim bench ARGS`: exec radsim-bench from this program's directory, so
// that the studies' signals and exit statuses are its own.
int exec_bench(int argc, char** argv) {
    std::string bench = self_dir(argv[0]) + "/radsim-bench";
    std::vector<char*> args{bench.data()};
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    args.push_back(nullptr);
    ::execv(bench.c_str(), args.data());
    std::fprintf(stderr,
                 "radsim: bench: cannot run %s: %s (build it: cmake --build --preset release)\n",
                 bench.c_str(), std::strerror(errno));
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc > 1 && std::string(argv[1]) == "bench") return exec_bench(argc, argv);
    if (argc > 1 && std::string(argv[1]) == "study") return exec_study(argc, argv);
    radsim::install_stop_handlers();
    CLI::App app{"radsim " RADSIM_VERSION " — radiosity lighting simulation for architecture"};
    app.set_version_flag("--version,-V", "radsim " RADSIM_VERSION);
    app.require_subcommand(1);

    radsim::CommonOptions common;
    std::string memory;
    CLI::App* solve = app.add_subcommand(
        "solve", "solve the radiosity of a scene; writes sensors.csv, patches.vtp, report.json");
    add_common(solve, common, memory);
    solve->add_option("--solver", common.solver, radsim::solver_names());
    solve
        ->add_option("--tolerance", common.tolerance, "relative residual at which the solver stops")
        ->check(CLI::Range(1e-15, 0.999999));
    solve->add_flag("--matrix-free", common.matrix_free,
                    "never store the form factors: shoot with rows computed on demand");
    solve->add_flag("--no-error-estimate", common.no_error_estimate,
                    "skip the sensors' error estimate (a second solve on coarser patches)");
    solve->add_option("--checkpoint", common.checkpoint,
                      "write the solution to FILE and resume from it when it exists");

    radsim::RenderCommandOptions ropt;
    CLI::App* render =
        app.add_subcommand("render", "render a camera of a scene: <camera>.pfm and <camera>.png");
    add_common(render, common, memory);
    render->add_option("--camera", ropt.camera, "camera name from the scene")->required();
    render
        ->add_option("--method", ropt.method,
                     "gather (radiosity + final gather), path (path tracer), light (light "
                     "tracer: paths from the luminaires, joined to the camera), bdpt "
                     "(bidirectional path tracer) or photon (photon map and final gather)")
        ->check(CLI::IsMember({"gather", "path", "light", "bdpt", "photon", "radiosity"}));
    render->add_option("--spp", ropt.spp, "samples per pixel (with --noise: of the first pass)")
        ->check(CLI::Range(1, 1 << 20));
    render->add_option("--noise", ropt.noise,
                       "render until the estimated relative error of 95% of the pixels is below "
                       "this (0.02: 2%), doubling the samples per pixel");
    render->add_option("--max-spp", ropt.max_spp, "the samples per pixel --noise may spend")
        ->check(CLI::Range(1, 1 << 20));
    render->add_option("--photons", ropt.photons, "photon paths for --method photon")
        ->check(CLI::Range(1.0, 1e9));
    render->add_option("--solver", common.solver, "radiosity solver for --method gather");
    render->add_option("--light-selection", ropt.light_selection, "power | uniform")
        ->check(CLI::IsMember({"power", "uniform"}));
    render->add_flag("--no-russian-roulette", ropt.no_russian_roulette,
                     "trace every path to the depth limit");
    render->add_option("--exposure", ropt.exposure, "display exposure in stops");
    render->add_option("--exposure-key", ropt.exposure_key,
                       "fixed display mapping: this luminance (cd/m²) is middle grey in every "
                       "image, so that variants compare (default: each image's own log-average)");
    render
        ->add_option("--luminance-range", ropt.luminance_range,
                     "false-colour map from MIN to MAX cd/m² (log scale; implies --false-colour)")
        ->delimiter(',')
        ->expected(2);
    render->add_flag("--false-colour", ropt.false_colour,
                     "also write <camera>_luminance.png, false colour in cd/m²");

    // Listed for --help only: main() hands `study` to the Python module and
    // `bench` to radsim-bench before parsing.
    app.add_subcommand("study",
                       "solve the variants of a study file (STUDY.json [--out DIR] [--scheduler "
                       "ADDRESS] [--workers N]); writes DIR/study.csv");
    app.add_subcommand(
        "bench",
        "benchmarks: run time against error (solvers, views, switches, effort, scaling, "
        "direct, sensors, rooms, hemicube, all); see radsim bench --help");

    radsim::ViewOptions vopt;
    CLI::App* view =
        app.add_subcommand("view", "show a patches.vtp (interactive, or --screenshot)");
    view->add_option("file", vopt.file,
                     "a patches.vtp, or a sensor set's sensors_<set>.vts or .vtp, written by "
                     "radsim solve")
        ->required();
    view->add_option("--array", vopt.array, "cell array to colour by (default lux)");
    view->add_option("--screenshot", vopt.screenshot, "render offscreen to this PNG and exit");
    view->add_option("--width", vopt.width, "screenshot width")->check(CLI::Range(16, 16384));
    view->add_option("--height", vopt.height, "screenshot height")->check(CLI::Range(16, 16384));
    view->add_flag("--log", vopt.log_scale, "logarithmic colour scale");
    view->add_option("--range", vopt.range,
                     "colour scale MIN,MAX in the array's unit, so that variants compare "
                     "(default: 1% to 99.5% of the area)")
        ->delimiter(',')
        ->expected(2);
    view->add_flag("--edges", vopt.edges, "draw patch edges");
    view->add_flag("--isolux", vopt.isolux,
                   "draw labelled contour lines of the array (isolux lines of lux)");
    view->add_option("--scene", vopt.scene, "the scene file whose --camera to look through");
    view->add_option("--camera", vopt.camera, "look through this camera of --scene");
    view->add_option("--up", vopt.up, "the model's up axis for the default view: z or y")
        ->check(CLI::IsMember({"z", "y"}));
    view->add_flag("--backfaces", vopt.backfaces,
                   "draw back faces in magenta (default: culled, a cut-away of rooms)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string msg = e.what();
        if (msg.find('\n') != std::string::npos) msg = msg.substr(0, msg.find('\n'));
        std::fprintf(stderr, "radsim: command line: %s (see radsim --help)\n", msg.c_str());
        return 2;
    }

    return radsim::run_with_exit_status("radsim", [&]() -> int {
        if (!memory.empty()) {
            common.memory_limit = radsim::parse_bytes(memory);
            if (common.memory_limit <= 0)
                throw radsim::InputError("radsim: --memory-limit: '" + memory +
                                         "' is not a size (e.g. 4G, 512M, 1e9)");
        } else {
            common.memory_limit = radsim::available_memory();
        }
        std::unique_ptr<tbb::global_control> threads;
        if (common.threads > 0)
            threads = std::make_unique<tbb::global_control>(
                tbb::global_control::max_allowed_parallelism, common.threads);
        if (*view) {
            int status = radsim::run_view(vopt);
            if (status == 0 && !vopt.screenshot.empty()) {
                size_t slash = vopt.screenshot.find_last_of('/');
                radsim::write_html_report(
                    slash == std::string::npos ? "." : vopt.screenshot.substr(0, slash));
            }
            return status;
        }
        if (*solve) return radsim::run_solve(common);
        if (*render) return radsim::run_render(common, ropt);
        return 1;
    });
}
