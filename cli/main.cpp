// radsim: radiosity lighting simulation for architecture. The command line
// of interface.md; exit statuses 0, 1, 2 (bad input), 3 (limit), 130/143.
#include <tbb/global_control.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <thread>

#include "cli/commands.h"
#include "cli/html_report.h"
#include "core/error.h"
#include "viewer/viewer.h"

#ifndef RADSIM_VERSION
#define RADSIM_VERSION "0.0.0"
#endif

namespace {

void on_signal(int sig) { radsim::request_stop(sig); }

double available_memory() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    double kb = 0;
    while (in >> key >> kb) {
        if (key == "MemAvailable:") return kb * 1024;
        in.ignore(256, '\n');
    }
    return 0;
}

// "2G", "512M", "1e9", "100000K" -> bytes; negative on error.
double parse_bytes(const std::string& s) {
    if (s.empty()) return -1;
    size_t pos = 0;
    double v;
    try {
        v = std::stod(s, &pos);
    } catch (...) {
        return -1;
    }
    std::string suf = s.substr(pos);
    double mul = 1;
    if (suf == "" || suf == "B") mul = 1;
    else if (suf == "K" || suf == "KB" || suf == "KiB") mul = 1024;
    else if (suf == "M" || suf == "MB" || suf == "MiB") mul = 1024.0 * 1024;
    else if (suf == "G" || suf == "GB" || suf == "GiB") mul = 1024.0 * 1024 * 1024;
    else return -1;
    return v > 0 && std::isfinite(v) ? v * mul : -1;
}

void add_common(CLI::App* c, radsim::CommonOptions& o, std::string& memory) {
    c->add_option("scene", o.scene, "scene file (JSON); default: the bundled Cornell box");
    c->add_option("--out", o.out, "output directory (default ./radsim-out/<scene name>)");
    c->add_option("--max-patch-area", o.max_patch_area, "largest patch area in m²")->check(CLI::PositiveNumber);
    c->add_option("--seed", o.seed, "random seed (same seed and threads: same output)")->check(CLI::NonNegativeNumber);
    c->add_option("--threads", o.threads, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
    c->add_option("--rays-per-patch", o.rays_per_patch, "hemisphere rays per patch for the form factors")->check(CLI::Range(1, 1 << 24));
    c->add_option("--sensor-rays", o.sensor_rays, "gather rays per sensor point")->check(CLI::Range(1, 1 << 24));
    c->add_option("--refine", o.refine, "adaptive subdivision passes where the radiosity varies (0-8)")->check(CLI::Range(0, 8));
    c->add_option("--memory-limit", memory, "stop with exit 3 beyond this many bytes (K, M, G suffixes; default: available memory)");
    c->add_flag("--quiet,-q", o.quiet, "no progress or summary");
}

}  // namespace

int main(int argc, char** argv) {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    CLI::App app{"radsim " RADSIM_VERSION " — radiosity lighting simulation for architecture"};
    app.set_version_flag("--version,-V", "radsim " RADSIM_VERSION);
    app.require_subcommand(1);

    radsim::CommonOptions common;
    std::string memory;
    CLI::App* solve = app.add_subcommand("solve", "solve the radiosity of a scene; writes sensors.csv, patches.vtp, report.json");
    add_common(solve, common, memory);
    solve->add_option("--solver", common.solver, "jacobi | gauss-seidel | shooting | bicgstab");
    solve->add_option("--tolerance", common.tolerance, "relative residual at which the solver stops")->check(CLI::Range(1e-15, 0.999999));
    solve->add_flag("--matrix-free", common.matrix_free, "never store the form factors: shoot with rows computed on demand");
    solve->add_option("--checkpoint", common.checkpoint, "write the solution to FILE and resume from it when it exists");

    radsim::RenderCommandOptions ropt;
    CLI::App* render = app.add_subcommand("render", "render a camera of a scene: <camera>.pfm and <camera>.png");
    add_common(render, common, memory);
    render->add_option("--camera", ropt.camera, "camera name from the scene")->required();
    render->add_option("--method", ropt.method, "gather (radiosity + final gather) or path (path tracer)")
        ->check(CLI::IsMember({"gather", "path", "radiosity"}));
    render->add_option("--spp", ropt.spp, "samples per pixel")->check(CLI::Range(1, 1 << 20));
    render->add_option("--solver", common.solver, "radiosity solver for --method gather");
    render->add_option("--light-selection", ropt.light_selection, "power | uniform")->check(CLI::IsMember({"power", "uniform"}));
    render->add_flag("--no-russian-roulette", ropt.no_russian_roulette, "trace every path to the depth limit");
    render->add_option("--exposure", ropt.exposure, "display exposure in stops");
    render->add_flag("--false-colour", ropt.false_colour, "also write <camera>_luminance.png, false colour in cd/m²");

    radsim::BenchOptions bopt;
    CLI::App* bench = app.add_subcommand("bench", "benchmarks: run time against error (solvers, views, switches, effort, scaling, direct, sensors, all)");
    bench->add_option("what", bopt.what, "solvers | views | switches | effort | scaling | direct | sensors | all")
        ->check(CLI::IsMember({"solvers", "views", "switches", "effort", "scaling", "direct", "sensors", "all"}));
    bench->add_option("--out", bopt.out, "directory for the CSV tables and PNG charts (default bench-out)");
    bench->add_option("--radiance", bopt.radiance, "directory of Radiance's rtrace and oconv, for bench effort");
    bench->add_option("--scenes", bopt.scenes, "bundled scenes for bench switches / effort / scaling / direct / sensors")->delimiter(',');
    bench->add_option("--tolerance", bopt.tolerance,
                      "bench switches: solve every scene at this tolerance (and the rays it implies) instead of its own")
        ->check(CLI::Range(1e-15, 0.999999));

    radsim::ViewOptions vopt;
    CLI::App* view = app.add_subcommand("view", "show a patches.vtp (interactive, or --screenshot)");
    view->add_option("file", vopt.file, "a patches.vtp written by radsim solve")->required();
    view->add_option("--array", vopt.array, "cell array to colour by (default lux)");
    view->add_option("--screenshot", vopt.screenshot, "render offscreen to this PNG and exit");
    view->add_option("--width", vopt.width, "screenshot width")->check(CLI::Range(16, 16384));
    view->add_option("--height", vopt.height, "screenshot height")->check(CLI::Range(16, 16384));
    view->add_flag("--log", vopt.log_scale, "logarithmic colour scale");
    view->add_flag("--edges", vopt.edges, "draw patch edges");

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

    try {
        if (!memory.empty()) {
            common.memory_limit = parse_bytes(memory);
            if (common.memory_limit <= 0)
                throw radsim::InputError("radsim: --memory-limit: '" + memory + "' is not a size (e.g. 4G, 512M, 1e9)");
        } else {
            common.memory_limit = available_memory();
        }
        std::unique_ptr<tbb::global_control> threads;
        if (common.threads > 0)
            threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, common.threads);
        if (*view) {
            int status = radsim::run_view(vopt);
            if (status == 0 && !vopt.screenshot.empty()) {
                size_t slash = vopt.screenshot.find_last_of('/');
                radsim::write_html_report(slash == std::string::npos ? "." : vopt.screenshot.substr(0, slash));
            }
            return status;
        }
        if (*solve) return radsim::run_solve(common);
        if (*render) return radsim::run_render(common, ropt);
        if (*bench) return radsim::run_bench(bopt);
    } catch (const radsim::InputError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    } catch (const radsim::LimitError& e) {
        std::fprintf(stderr, "radsim: limit reached: %s\n", e.what());
        return 3;
    } catch (const radsim::Interrupted& e) {
        std::fprintf(stderr, "radsim: interrupted\n");
        return 128 + e.signal;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "radsim: limit reached: out of memory: raise --max-patch-area or lower --rays-per-patch\n");
        return 3;
    } catch (const std::exception& e) {
        if (int s = radsim::stop_signal()) {
            std::fprintf(stderr, "radsim: interrupted\n");
            return 128 + s;
        }
        std::fprintf(stderr, "radsim: error: %s\n", e.what());
        return 1;
    }
    return 1;
}
