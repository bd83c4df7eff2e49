// radsim._radsim: the solve pipeline for Python (pybind11). The Python layer
// (radsim/__init__.py) keeps the scene as the JSON document of interface.md
// and hands its text here; this side reads it with the scene reader, applies
// the run options as the command line does, runs the pipeline, and returns
// the results as NumPy arrays and report.json's text. Input errors raise
// radsim.InputError and limits radsim.LimitError with the command line's
// one-line messages (interface.md, "Additions", Python).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

#include "cli/commands.h"
#include "cli/solve_outputs.h"
#include "core/error.h"
#include "core/photometry.h"
#include "core/scene_reader.h"
#include "pipeline/effort.h"
#include "pipeline/exit_status.h"
#include "pipeline/pipeline.h"
#include "pipeline/reuse.h"
#include "solvers/views/bidirectional.h"
#include "solvers/views/final_gather.h"
#include "solvers/views/light_tracer.h"
#include "solvers/views/path_tracer.h"
#include "solvers/views/photon_mapper.h"
#include "solvers/views/progressive.h"

namespace py = pybind11;

namespace radsim {
namespace {

// One solve: the scene it was made of, the pipeline's result and what
// `radsim solve` would write of it.
struct PySolution {
    Scene scene;
    std::unique_ptr<RunResult> result = std::make_unique<RunResult>();
    SolveOutputs outputs;
};

// A Scene's reuse cache (pipeline/reuse.h): one solve at a time uses it.
struct PyCache {
    std::mutex lock;
    ReuseCache cache;
};

// An (n, 3) float64 array of f(i) for i < n.
template <class F>
py::array_t<double> rows3(size_t n, F f) {
    py::array_t<double> a({py::ssize_t(n), py::ssize_t(3)});
    auto m = a.mutable_unchecked<2>();
    for (size_t i = 0; i < n; ++i) {
        const Vec3 v = f(i);
        m(i, 0) = v.x;
        m(i, 1) = v.y;
        m(i, 2) = v.z;
    }
    return a;
}
template <class F>
py::array_t<double> column(size_t n, F f) {
    py::array_t<double> a{py::ssize_t(n)};
    auto m = a.mutable_unchecked<1>();
    for (size_t i = 0; i < n; ++i) m(i) = f(i);
    return a;
}
Vec3 rgb(const Rgb& c) { return {c.r, c.g, c.b}; }

// The run options of the command line, from Python keywords (None: the scene's own).
CommonOptions common_options(const py::dict& kw) {
    CommonOptions o;
    o.quiet = true;
    auto get = [&kw](const char* k) { return kw.contains(k) && !kw[k].is_none(); };
    if (get("tolerance")) o.tolerance = kw["tolerance"].cast<double>();
    if (get("seed")) o.seed = kw["seed"].cast<long long>();
    if (get("threads")) o.threads = kw["threads"].cast<int>();
    if (get("max_patch_area")) o.max_patch_area = kw["max_patch_area"].cast<double>();
    if (get("solver")) o.solver = kw["solver"].cast<std::string>();
    if (get("mesh")) o.mesh = kw["mesh"].cast<std::string>();
    if (get("rays_per_patch")) o.rays_per_patch = kw["rays_per_patch"].cast<int>();
    if (get("sensor_rays")) o.sensor_rays = kw["sensor_rays"].cast<int>();
    if (get("refine")) o.refine = kw["refine"].cast<int>();
    if (get("matrix_free")) o.matrix_free = kw["matrix_free"].cast<bool>();
    if (get("fix_orientation")) o.fix_orientation = kw["fix_orientation"].cast<bool>();
    if (get("error_estimate")) o.no_error_estimate = !kw["error_estimate"].cast<bool>();
    // The command line's ranges (cli/main.cpp), with its messages' names.
    auto refuse = [](const char* option, const std::string& why) {
        throw InputError(std::string("radsim: ") + option + ": " + why);
    };
    if (get("tolerance") && !(o.tolerance >= 1e-15 && o.tolerance <= 0.999999))
        refuse("tolerance", "must be in [1e-15, 0.999999]");
    if (get("seed") && o.seed < 0) refuse("seed", "must not be negative");
    if (get("threads") && (o.threads < 0 || o.threads > 1024))
        refuse("threads", "must be in [0, 1024]");
    if (get("max_patch_area") && !(o.max_patch_area > 0))
        refuse("max_patch_area", "must be positive");
    if (get("rays_per_patch") && (o.rays_per_patch < 1 || o.rays_per_patch > (1 << 24)))
        refuse("rays_per_patch", "must be in [1, 16777216]");
    if (get("sensor_rays") && (o.sensor_rays < 1 || o.sensor_rays > (1 << 24)))
        refuse("sensor_rays", "must be in [1, 16777216]");
    if (get("refine") && (o.refine < 0 || o.refine > 8)) refuse("refine", "must be in [0, 8]");
    return o;
}

std::unique_ptr<PySolution> solve(const std::string& text, const std::string& path,
                                  const py::dict& kw, PyCache* cache) {
    const CommonOptions o = common_options(kw);
    auto sol = std::make_unique<PySolution>();
    {
        py::gil_scoped_release unlocked;
        const auto t0 = std::chrono::steady_clock::now();
        sol->scene = read_scene_text(text, path);
        apply_options(o, sol->scene);
        const double t_load =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::unique_ptr<tbb::global_control> threads;
        if (o.threads > 0)
            threads = std::make_unique<tbb::global_control>(
                tbb::global_control::max_allowed_parallelism, o.threads);
        RunOptions ro;
        ro.settings = sol->scene.settings;
        ro.memory_limit = available_memory();
        ro.estimate_error = true;
        std::unique_lock<std::mutex> held;
        if (cache) {
            held = std::unique_lock<std::mutex>(cache->lock);
            ro.reuse = &cache->cache;
        }
        run_pipeline(sol->scene, ro, *sol->result);
        const double total =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        sol->outputs = solve_outputs(sol->scene, *sol->result, t_load, total);
    }
    const RadiositySolution& s = sol->result->solution;
    if (!s.converged) {
        char msg[512];
        std::snprintf(msg, sizeof msg,
                      "%s: the solver reached max_iterations (%d) at residual %.2e without "
                      "meeting its residual of %.1e (a hundredth of the tolerance) and the 1e-6 "
                      "energy balance: raise settings.max_iterations or try solver='bicgstab'",
                      sol->scene.source.c_str(), sol->scene.settings.max_iterations, s.residual,
                      solver_residual(target_error(sol->scene.settings)));
        throw LimitError(msg);
    }
    return sol;
}

// Each sensor set's readings, as sensors.csv has them (interface.md): name ->
// {"position", "normal": (n, 3) m; "E": (n, 3) W/m²; "lux", "lux_direct",
// "lux_reflected"; "status": "ok" or "inside"; "daylight_factor" (percent,
// under a sky; NaN where sensors.csv leaves it empty) and "sky_component"
// (percent of the sky's horizontal illuminance, under a sky); "lux_error" (the error
// estimate's bound, with the estimate; NaN inside)}.
py::dict sensors(const PySolution& sol) {
    const Scene& scene = sol.scene;
    const RunResult& r = *sol.result;
    const bool daylight = daylight_only(scene);
    py::dict sets;
    for (size_t s = 0; s < scene.sensor_sets.size(); ++s) {
        const SensorSet& set = scene.sensor_sets[s];
        const std::vector<SensorReading>& rd = r.sensors[s];
        const size_t n = set.points.size();
        py::dict d;
        d["position"] = rows3(n, [&](size_t k) { return set.points[k].position; });
        d["normal"] = rows3(n, [&](size_t k) { return set.points[k].normal; });
        d["E"] = rows3(n, [&](size_t k) { return rgb(rd[k].total()); });
        d["lux"] = column(n, [&](size_t k) { return to_photometric(rd[k].total()); });
        d["lux_direct"] = column(n, [&](size_t k) { return to_photometric(rd[k].direct); });
        d["lux_reflected"] = column(n, [&](size_t k) { return to_photometric(rd[k].indirect); });
        py::list status;
        for (size_t k = 0; k < n; ++k) status.append(rd[k].inside ? "inside" : "ok");
        d["status"] = py::module_::import("numpy").attr("array")(status);
        if (scene.sky) {
            const double e_h = scene.sky->diffuse_horizontal_lux;
            d["daylight_factor"] = column(n, [&](size_t k) {
                return daylight ? 100 * to_photometric(rd[k].total()) / e_h : std::nan("");
            });
            d["sky_component"] =
                column(n, [&](size_t k) { return 100 * to_photometric(rd[k].sky) / e_h; });
        }
        if (r.error_estimate.estimated)
            d["lux_error"] = column(
                n, [&](size_t k) { return kLuminousEfficacy * r.error_estimate.bound[s][k]; });
        sets[py::str(set.name)] = d;
    }
    return sets;
}

// The patches, as patches.vtp has them: "centroid", "normal" (n, 3);
// "area" m²; "radiosity" and "irradiance" (n, 3) W/m²; "lux" (of the
// irradiance); "material": each patch's material name.
py::dict patches(const PySolution& sol) {
    const PatchMesh& m = sol.result->mesh;
    const RadiositySolution& s = sol.result->solution;
    const size_t n = m.size();
    py::dict d;
    d["centroid"] = rows3(n, [&](size_t i) { return m.centroid[i]; });
    d["normal"] = rows3(n, [&](size_t i) { return m.normal[i]; });
    d["area"] = column(n, [&](size_t i) { return m.area[i]; });
    d["radiosity"] = rows3(n, [&](size_t i) { return rgb(s.radiosity[i]); });
    d["irradiance"] = rows3(n, [&](size_t i) { return rgb(s.irradiance[i]); });
    d["lux"] = column(n, [&](size_t i) { return to_photometric(s.irradiance[i]); });
    py::list names;
    for (size_t i = 0; i < n; ++i) names.append(sol.scene.materials[size_t(m.material[i])].name);
    d["material"] = py::module_::import("numpy").attr("array")(names);
    return d;
}

// A camera of the scene rendered as `radsim render` renders it (the same
// defaults and seed): an (height, width, 3) float64 array of radiance,
// W/(m²·sr), row 0 the top. "gather" and "radiosity" from this solution,
// "path", "light", "bdpt" and "photon" by path, light or bidirectional path
// tracing or photon mapping of its geometry. noise > 0: passes until the
// noise estimate is at most it (progressive.h), within max_spp.
py::array_t<double> render(const PySolution& sol, const std::string& camera,
                           const std::string& method, int spp, bool russian_roulette,
                           const std::string& light_selection, double noise, int max_spp,
                           double photons) {
    const Scene& scene = sol.scene;
    const Camera* cam = &find_camera(scene, camera);
    if (method != "gather" && method != "radiosity" && method != "path" && method != "light" &&
        method != "bdpt" && method != "photon")
        throw InputError("radsim: render: method '" + method +
                         "' is not a method (gather, radiosity, path, light, bdpt, photon)");
    if ((method == "light" || method == "bdpt" || method == "photon") && scene.sky)
        throw InputError(scene.source + ": sky: method " + method +
                         " starts its light paths at the emitters and luminaires, not at the "
                         "sky; render daylight with method path or gather");
    if (light_selection != "power" && light_selection != "uniform")
        throw InputError("radsim: render: light_selection '" + light_selection +
                         "' is not one (power, uniform)");
    if (spp < 0 || spp > (1 << 20)) throw InputError("radsim: render: spp must be in [1, 1048576]");
    if (!(noise == 0 || (noise > 0 && noise < 1)))
        throw InputError("radsim: render: noise must be a relative error between 0 and 1");
    if (max_spp < 1 || max_spp > (1 << 20))
        throw InputError("radsim: render: max_spp must be in [1, 1048576]");
    if (!(photons >= 0 && photons <= 1e9))
        throw InputError("radsim: render: photons must be in [1, 1e9]");
    const RunResult& r = *sol.result;
    RenderOptions ro;
    ro.seed = scene.settings.seed;
    ro.russian_roulette = russian_roulette;
    ro.power_light_selection = light_selection == "power";
    ro.spp = spp > 0 ? spp : default_spp(method);
    ro.luminaires = r.point_lights.get();
    ro.sky = r.sky.get();
    if (photons > 0) ro.photons = size_t(photons);
    Image img;
    {
        py::gil_scoped_release unlocked;
        std::unique_ptr<PhotonMapper> map;
        if (method == "photon") map = std::make_unique<PhotonMapper>(*r.geometry, ro);
        const RenderPass pass = [&](const RenderOptions& po, RenderStats* st, Image* var) {
            if (method == "path") return render_path(*r.geometry, *cam, po, st, var);
            if (method == "light") return render_light(*r.geometry, *cam, po, st, var);
            if (method == "bdpt") return render_bidirectional(*r.geometry, *cam, po, st, var);
            if (method == "photon") return map->render(*cam, po, st, var);
            return render_gather(*r.geometry, *cam, r.solution.radiosity, po, method == "gather",
                                 st, var);
        };
        img = render_progressive(pass, ro, noise > 0 ? noise : HUGE_VAL,
                                 noise > 0 ? std::max(max_spp, ro.spp) : ro.spp, nullptr, nullptr,
                                 nullptr);
    }
    py::array_t<double> a({py::ssize_t(img.height), py::ssize_t(img.width), py::ssize_t(3)});
    auto m = a.mutable_unchecked<3>();
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const Rgb& c = img.at(x, y);
            m(y, x, 0) = c.r;
            m(y, x, 1) = c.g;
            m(y, x, 2) = c.b;
        }
    return a;
}

}  // namespace
}  // namespace radsim

PYBIND11_MODULE(_radsim, m) {
    using namespace radsim;
    m.doc() = "radsim's solve pipeline (use the radsim package, not this module)";
    static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
    static py::exception<LimitError> limit_error(m, "LimitError", PyExc_RuntimeError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const InputError& e) {
            input_error(e.what());
        } catch (const LimitError& e) {
            limit_error(e.what());
        }
    });
    py::class_<PySolution>(m, "_Solution")
        .def_property_readonly("report_json",
                               [](const PySolution& s) { return s.outputs.report.dump(); })
        .def_property_readonly("sensors_csv",
                               [](const PySolution& s) { return s.outputs.sensors_csv; })
        .def("sensors", &sensors)
        .def("render", &render, py::arg("camera"), py::arg("method") = "gather", py::arg("spp") = 0,
             py::arg("russian_roulette") = true, py::arg("light_selection") = "power",
             py::arg("noise") = 0.0, py::arg("max_spp") = 4096, py::arg("photons") = 0.0)
        .def("patches", &patches)
        .def(
            "write",
            [](const PySolution& s, const std::string& dir, bool reuse_file) {
                py::gil_scoped_release unlocked;
                write_solve_outputs(s.scene, *s.result, s.outputs, dir, "", reuse_file);
            },
            py::arg("dir"), py::arg("reuse_file") = false);
    m.def(
        "check",
        [](const std::string& text, const std::string& path) {
            py::gil_scoped_release unlocked;
            read_scene_text(text, path);
        },
        py::arg("text"), py::arg("path"));
    py::class_<PyCache>(m, "Cache")
        .def(py::init<>())
        .def_property_readonly("mesh_patches",
                               [](PyCache& c) {
                                   std::lock_guard<std::mutex> g(c.lock);
                                   return c.cache.mesh_key ? c.cache.mesh.size() : size_t(0);
                               })
        .def("clear", [](PyCache& c) {
            std::lock_guard<std::mutex> g(c.lock);
            c.cache = ReuseCache{};
        });
    m.def("solve", &solve, py::arg("text"), py::arg("path"), py::arg("options"),
          py::arg("cache") = nullptr);
}
