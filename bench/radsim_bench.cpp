// radsim-bench: the studies of `radsim bench` (radsim runs this program,
// built beside it), one file per study:
//   solvers   bench_solvers.cpp     every solver against the system solved to 1e-10
//   views     bench_views.cpp       image error against time, every view method
//   switches  bench_switches.cpp    each "skip what the scene doesn't need" switch on and off
//   effort    bench_effort.cpp      rays against sensor error, beside Radiance's rtrace
//   scaling   bench_scaling.cpp     time and memory against patch count
//   direct    bench_direct.cpp      the direct pass against closed forms and brute force
//   sensors   bench_sensors.cpp     every sensor point against a path-traced reference
//   rooms     bench_rooms.cpp       a building of N closed lit rooms, both meshes, against N
//   hemicube  bench_hemicube.cpp    the hemicube's form factors against the ray-cast ones
// Tables go to stdout and to OUT/*.csv (default bench-out/), charts to OUT/*.png.
#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "bench/bench.h"
#include "bench/bench_util.h"
#include "core/error.h"
#include "core/scene_reader.h"
#include "pipeline/bundled_data.h"
#include "pipeline/exit_status.h"

namespace radsim {

int run_bench(const BenchOptions& b) {
    // Every named scene is read before any benchmark starts, so that a typo
    // fails at once (exit 2, one line) instead of after minutes of work.
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    for (const std::string& name : b.scenes) {
        struct stat st {};
        const std::string file = bench::bench_scene_file(data, name);
        if (::stat(file.c_str(), &st) != 0)
            throw InputError("radsim bench: --scenes: '" + name +
                             "' is neither a bundled scene (a folder of " + data +
                             ") nor a scene file");
        (void)read_scene_file(file);
    }
    ::mkdir(b.out.c_str(), 0777);
    const std::string& what = b.what;
    std::vector<std::string> effort_scenes = b.scenes;
    if (effort_scenes.empty())
        effort_scenes = {"furnace", "cornell-box", "office", "two-rooms", "fzk-haus"};
    std::vector<std::string> scaling_scenes = b.scenes;
    if (scaling_scenes.empty()) scaling_scenes = {"office", "fzk-haus"};
    if (what == "solvers") return bench_solvers(b.out);
    if (what == "views") return bench_views(b.out);
    std::vector<std::string> switch_scenes = b.scenes;
    if (switch_scenes.empty())
        switch_scenes = {"furnace", "luminous-ceiling", "cornell-box",
                         "office",  "two-rooms",        "fzk-haus"};
    if (what == "switches") return bench_switches(b.out, switch_scenes, b.tolerance);
    if (what == "effort") return bench_effort(b.out, b.radiance, effort_scenes);
    if (what == "scaling") return bench_scaling(b.out, scaling_scenes);
    std::vector<std::string> direct_scenes = b.scenes;
    if (direct_scenes.empty())
        direct_scenes = {"cornell-box", "office", "two-rooms", "luminous-ceiling", "fzk-haus"};
    if (what == "direct") return bench_direct(b.out, direct_scenes);
    std::vector<std::string> sensor_scenes = b.scenes;
    if (sensor_scenes.empty()) sensor_scenes = {"cornell-box", "office", "two-rooms", "fzk-haus"};
    if (what == "sensors")
        return bench_sensors(b.out, sensor_scenes, b.scale, b.defaults, b.hierarchical);
    const std::vector<bool> rooms_meshes =
        b.mesh_given ? std::vector<bool>{b.hierarchical} : std::vector<bool>{false, true};
    if (what == "rooms") return bench_rooms(b.out, b.rooms, rooms_meshes);
    std::vector<std::string> hemicube_scenes = b.scenes;
    if (hemicube_scenes.empty()) hemicube_scenes = {"cornell-box", "office"};
    if (what == "hemicube") return bench_hemicube(b.out, hemicube_scenes);
    if (what == "all")
        return bench_solvers(b.out) | bench_views(b.out) |
               bench_switches(b.out, switch_scenes, b.tolerance) |
               bench_effort(b.out, b.radiance, effort_scenes) |
               bench_scaling(b.out, scaling_scenes) | bench_direct(b.out, direct_scenes) |
               bench_sensors(b.out, sensor_scenes, b.scale, b.defaults) |
               bench_rooms(b.out, b.rooms, rooms_meshes) | bench_hemicube(b.out, hemicube_scenes);
    std::fprintf(stderr,
                 "radsim bench: '%s' is not a benchmark (solvers, views, switches, effort, "
                 "scaling, direct, sensors, rooms, hemicube, all)\n",
                 what.c_str());
    return 2;
}

}  // namespace radsim

int main(int argc, char** argv) {
    radsim::install_stop_handlers();
    CLI::App app{"radsim bench — run time against error (radsim-bench)"};
    app.name("radsim bench");
    radsim::BenchOptions b;
    app.add_option("what", b.what,
                   "solvers | views | switches | effort | scaling | direct | sensors | rooms | "
                   "hemicube | all")
        ->check(CLI::IsMember({"solvers", "views", "switches", "effort", "scaling", "direct",
                               "sensors", "rooms", "hemicube", "all"}));
    app.add_option("--out", b.out,
                   "directory for the CSV tables and PNG charts (default bench-out)");
    app.add_option("--radiance", b.radiance,
                   "directory of Radiance's rtrace and oconv, for bench effort");
    app.add_option("--scenes", b.scenes,
                   "bundled scenes (or scene files: bench/scenes/) for bench switches / effort / "
                   "scaling / direct / sensors")
        ->delimiter(',');
    app.add_option("--rooms", b.rooms, "bench rooms: building sizes in rooms (default 1,2,4,8)")
        ->delimiter(',')
        ->check(CLI::Range(1, 100000));
    app.add_option("--scale", b.scale,
                   "bench sensors: every length of the scenes times this (0.01, 100)")
        ->check(CLI::Range(1e-4, 1e4));
    app.add_flag("--defaults", b.defaults,
                 "bench sensors: without the scenes' max_patch_area (the patch size radsim "
                 "chooses)");
    std::string mesh;
    app.add_option("--mesh", mesh,
                   "bench sensors: uniform (the default) or hierarchical; bench rooms: only this "
                   "mesh (default both)")
        ->check(CLI::IsMember({"uniform", "hierarchical"}));
    app.add_option("--tolerance", b.tolerance,
                   "bench switches: solve every scene at this tolerance (and the rays it implies) "
                   "instead of its own")
        ->check(CLI::Range(1e-15, 0.999999));
    try {
        app.parse(argc, argv);
        b.hierarchical = mesh == "hierarchical";
        b.mesh_given = !mesh.empty();
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string msg = e.what();
        if (msg.find('\n') != std::string::npos) msg = msg.substr(0, msg.find('\n'));
        std::fprintf(stderr, "radsim: command line: %s (see radsim bench --help)\n", msg.c_str());
        return 2;
    }
    return radsim::run_with_exit_status("radsim", [&] { return radsim::run_bench(b); });
}
