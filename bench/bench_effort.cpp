// `radsim bench effort`: run time against error on the reference scenes, for
// radsim at several efforts and for Radiance (`rtrace -I`) beside it.
//
// Scenes: the furnace (exact answer B = E/(1-ρ)), the Cornell box, the office,
// the two-room floor and the FZK-Haus with its ten lamps. For the comparison
// with Radiance, whose `light` material does not reflect, every emitter gets
// reflectance 0 in both programs (the furnace, where every surface emits and
// reflects, is radsim only). The reference for the other rooms is radsim's
// path tracer (independent of the radiosity solution) at many samples per
// sensor point; Radiance's longest run is reported against it too, so that
// the two independent estimators check each other.
//
// Per run: wall time, rays, memory (radsim: the peak resident memory of the
// run above what the process held before it; Radiance: the peak of the summed
// resident memory of oconv/rtrace and its workers), sensor irradiance error
// (relative RMS and maximum), and for radsim's runs on the scene's own mesh
// the relative RMS of the reflected patch radiosity B - E (area-weighted)
// against a reference solve with many rays per patch (exact for the furnace).
// radsim's series: patch size, rays per patch,
// --tolerance (the defaults of solvers/effort.h), and the four solvers.
// Tables: OUT/effort.csv; charts: OUT/effort_<scene>.png (log-log, one curve
// per method).
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "bench/bench.h"
#include "bench/bench_util.h"
#include "core/error.h"
#include "core/photometry.h"
#include "core/radiance_export.h"
#include "core/scene_reader.h"
#include "pipeline/bundled_data.h"
#include "pipeline/pipeline.h"
#include "viewer/chart.h"

namespace radsim {

namespace {

using namespace bench;

struct Point {
    std::string program, method, effort;
    size_t patches = 0, rays = 0;
    double seconds = 0, peak_mb = 0, rms = 0, max = 0;
    double b_rms = -1;  // reflected patch radiosity, rel. RMS; -1: not on the reference mesh
};

// The reference for the patch radiosity: the reflected part B - E per patch of
// the scene's own mesh, and the patch areas for the weights.
struct PatchReference {
    std::vector<Rgb> reflected;
    std::vector<double> area;
};

std::vector<Rgb> reflected_part(const RunResult& r) {
    std::vector<Rgb> v(r.mesh.size());
    for (size_t i = 0; i < v.size(); ++i) v[i] = r.solution.radiosity[i] - r.mesh.exitance[i];
    return v;
}

// Radiance's irradiance mode at one effort: ambient bounces, divisions, and
// the direct-light subdivision of area sources (-ds) and weight limit (-lw),
// with -aa 0: pure Monte Carlo, no irradiance cache. The cache is the wrong
// tool for scattered sensor points (every point needs fresh records at every
// bounce): on the Cornell box -ab 5 -ad 1024 -aa 0.1 took 136 s for 6.9%
// against 2.5 s for 1.5% with -aa 0 (measured here, 2 processes). Finer -ds
// matters as much as -ad: at the default 0.2 the direct light of the lamp is
// off by up to 70% at sensors near it. Source sampling is not jittered
// (-dj 0): with -dj 0.7 its noise does not fall with -ad, and the office's
// error went 0.6% / 1.5% / 0.37% / 2.0% up the ladder; with -dj 0 it falls
// steadily, 0.71% / 0.54% / 0.48% / 0.45%.
struct RadianceEffort {
    const char* label;
    int ab, ad;
    double ds, lw;
};

const RadianceEffort kRadianceLadder[] = {
    {"ab4 ad256", 4, 256, 0.05, 1e-4},
    {"ab5 ad1024", 5, 1024, 0.02, 1e-4},
    {"ab6 ad4096", 6, 4096, 0.01, 1e-4},
    {"ab8 ad16384", 8, 16384, 0.01, 1e-5},
};

std::vector<std::string> rtrace_args(const std::string& bin, const RadianceEffort& e,
                                     const std::string& oct) {
    auto s = [](double v) {
        std::ostringstream o;
        o << v;
        return o.str();
    };
    return {bin + "/rtrace", "-h",  "-I+",   "-w",  "-n",  "2",     "-ab",
            s(e.ab),         "-ad", s(e.ad), "-aa", "0",   "-ds",   s(e.ds),
            "-dj",           "0",   "-lr",   "-12", "-lw", s(e.lw), oct};
}

// Radiance's binaries: --radiance DIR, $RADSIM_RADIANCE, or the copy that
// scripts/install-radiance.sh puts into .venv-radiance (pyradiance from PyPI)
// of the source tree or of the working directory.
std::string find_radiance(const std::string& given) {
    std::vector<std::string> cand;
    if (!given.empty()) cand.push_back(given);
    if (const char* e = std::getenv("RADSIM_RADIANCE")) cand.push_back(e);
    // The checkout this radsim was built from, then the working directory.
    std::string root = bundled_scene_path();
    root = root.substr(0, root.rfind("/data/"));
    for (const std::string& at :
         {root + "/.venv-radiance/bin-dir", std::string(".venv-radiance/bin-dir")}) {
        std::ifstream f(at);
        std::string line;
        if (std::getline(f, line)) cand.push_back(line);
    }
    for (const auto& d : cand) {
        struct stat st {};
        if (::stat((d + "/rtrace").c_str(), &st) == 0) return d;
    }
    return "";
}

// RAYPATH for a pyradiance install: its lib/ beside bin/ holds rayinit.cal.
std::vector<std::string> radiance_env(const std::string& bin) {
    std::string lib = bin.substr(0, bin.rfind('/')) + "/lib";
    return {"RAYPATH=.:" + lib};
}

std::vector<Rgb> read_rtrace_output(const std::string& path, size_t n) {
    std::ifstream f(path);
    std::vector<Rgb> out;
    double r, g, b;
    while (out.size() < n && (f >> r >> g >> b)) out.push_back(Rgb(r, g, b));
    return out;
}

struct Ctx {
    std::string out, radiance;
    int reference_samples = 40000;
    std::ofstream csv;
};

void record(Ctx& c, const std::string& scene, const Point& p, std::vector<Point>& pts) {
    char b[32] = "-";
    if (p.b_rms >= 0) std::snprintf(b, sizeof b, "%9.2e", p.b_rms);
    std::printf("%-12s %-9s %-20s %-18s %8zu %9.2f %12zu %8.0f %9.2e %9.2e %9s\n", scene.c_str(),
                p.program.c_str(), p.method.c_str(), p.effort.c_str(), p.patches, p.seconds, p.rays,
                p.peak_mb, p.rms, p.max, b);
    std::fflush(stdout);
    c.csv << scene << "," << p.program << "," << p.method << "," << p.effort << "," << p.patches
          << "," << p.seconds << "," << p.rays << "," << p.peak_mb << "," << p.rms << "," << p.max
          << ",";
    if (p.b_rms >= 0) c.csv << p.b_rms;
    c.csv << "\n";
    c.csv.flush();
    pts.push_back(p);
}

Point run_radsim(const Scene& scene, const Settings& st, const std::string& method,
                 const std::string& effort, const std::vector<Rgb>& ref,
                 const PatchReference& bref) {
    RunOptions ro;
    ro.settings = st;
    const double rss0 = reset_peak_memory();
    double t0 = now();
    RunResult r;
    run_pipeline(scene, ro, r);
    Point p{"radsim", method, effort};
    p.seconds = now() - t0;
    p.peak_mb = (peak_memory_bytes() - rss0) / 1e6;
    p.patches = r.mesh.size();
    p.rays = r.rays;
    std::vector<Rgb> s = flatten(r.sensors);
    p.rms = rel_rms(s, ref);
    p.max = rel_max(s, ref);
    if (r.mesh.size() == bref.reflected.size() && !r.solution.radiosity.empty())
        p.b_rms = rel_rms(reflected_part(r), bref.reflected, &bref.area);
    return p;
}

// Runs oconv once and rtrace at one effort; false when Radiance failed.
bool run_radiance(const Ctx& c, const std::string& dir, const RadianceEffort& e, size_t n,
                  const std::vector<Rgb>& ref, Point& p, std::vector<Rgb>* values = nullptr) {
    auto env = radiance_env(c.radiance);
    ProcessResult oc =
        run_process({c.radiance + "/oconv", dir + "/scene.rad"}, "", dir + "/scene.oct", env);
    if (oc.status != 0) return false;
    ProcessResult rt = run_process(rtrace_args(c.radiance, e, dir + "/scene.oct"),
                                   dir + "/sensors.pts", dir + "/irradiance.txt", env);
    std::vector<Rgb> v = read_rtrace_output(dir + "/irradiance.txt", n);
    if (rt.status != 0 || v.size() != n) return false;
    p = Point{"radiance", "rtrace -I", e.label};
    p.seconds = oc.seconds + rt.seconds;
    p.peak_mb = std::max(oc.max_rss, rt.max_rss) / 1e6;
    p.rms = rel_rms(v, ref);
    p.max = rel_max(v, ref);
    if (values) *values = v;
    return true;
}

void chart(const Ctx& c, const std::string& scene, const std::vector<Point>& pts) {
    ChartSpec spec;
    spec.title = scene + ": sensor irradiance error against time";
    spec.x_label = "wall time (s)";
    spec.y_label = "relative RMS error";
    std::vector<std::string> methods;
    // The solvers at default settings are one series of separate points.
    auto series_of = [](const Point& p) {
        return p.program + " " +
               (p.method.rfind("solver ", 0) == 0 ? std::string("solvers (default)") : p.method);
    };
    for (const Point& p : pts)
        if (std::find(methods.begin(), methods.end(), series_of(p)) == methods.end())
            methods.push_back(series_of(p));
    for (const std::string& m : methods) {
        ChartSeries s{m, {}, {}};
        s.markers_only = m.find("solvers") != std::string::npos;
        for (const Point& p : pts)
            if (series_of(p) == m) s.x.push_back(p.seconds), s.y.push_back(p.rms);
        spec.series.push_back(s);
    }
    std::string png = c.out + "/effort_" + scene + ".png";
    std::string why = write_loglog_chart(png, spec);
    std::printf(why.empty() ? "wrote %s\n" : "no chart %s: %s\n", png.c_str(), why.c_str());
}

// The cheapest run of `program` whose error is at most `err`, or null.
const Point* cheapest_within(const std::vector<Point>& pts, const std::string& program,
                             double err) {
    const Point* best = nullptr;
    for (const Point& p : pts)
        if (p.program == program && p.rms <= err && (!best || p.seconds < best->seconds)) best = &p;
    return best;
}

// `scene`: a bundled scene's name, or the path of a scene file (named by its
// folder: bench/scenes/).
void bench_scene(Ctx& c, const std::string& data, const std::string& scene_arg) {
    const std::string path = bench_scene_file(data, scene_arg);
    const std::string name = bench_scene_name(scene_arg);
    Scene scene = read_scene_file(path);
    const bool furnace = name == "furnace";
    if (!furnace)
        for (Material& m : scene.materials)
            if (m.emits()) m.reflectance = Rgb(0.0);
    const Settings base = scene.settings;
    size_t n = 0;
    for (auto& s : scene.sensor_sets) n += s.points.size();

    std::vector<Rgb> ref;
    double t0 = now();
    if (furnace) {
        // Closed box, every surface emitting M and reflecting ρ: B = M/(1-ρ)
        // everywhere, and so is the irradiance at any inner point.
        const Material& m = scene.materials[0];
        Rgb b(m.exitance.r / (1 - m.reflectance.r), m.exitance.g / (1 - m.reflectance.g),
              m.exitance.b / (1 - m.reflectance.b));
        ref.assign(n, b);
        std::printf("%s: exact reference B = M/(1-ρ) = %.6g W/m²\n", name.c_str(), luminance_y(b));
    } else {
        MeshingOptions mo;
        mo.max_patch_area = base.max_patch_area;
        PatchMesh mesh = mesh_scene(scene, mo);
        SceneGeometry geo(mesh);
        // Two independent halves: their mean is the reference, and half their
        // difference estimates its own noise (the floor of every error below).
        // More samples until that noise is below 0.25% (light through a window
        // is noisier to path trace than a lamp), at most 100 times as many.
        int samples = c.reference_samples;
        std::vector<Rgb> a, b;
        double noise = 0;
        for (;;) {
            a = reference_sensors(geo, scene, samples / 2, 77);
            b = reference_sensors(geo, scene, samples / 2, 7777777);
            noise = 0.5 * rel_rms(a, b);
            if (noise <= 0.0025 || samples >= 100 * c.reference_samples) break;
            // The noise falls as the square root of the samples.
            const double more = std::min(100.0 * c.reference_samples / samples,
                                         std::ceil(std::pow(noise / 0.002, 2)));
            samples = int(samples * std::max(2.0, more));
        }
        ref.resize(n);
        for (size_t i = 0; i < n; ++i) ref[i] = (a[i] + b[i]) * 0.5;
        std::printf(
            "%s: reference = path tracing, %d samples at each of %zu sensor points, %.1f s; its "
            "own noise "
            "about %.4f rel RMS\n",
            name.c_str(), samples, n, now() - t0, noise);
    }
    // The patch radiosity's reference on the scene's own mesh: exact for the
    // furnace; elsewhere two independent solves (seeds apart from the runs') at half of
    // min(16384, max(4096, 2e8 / patches)) rays per patch each, averaged, and
    // half their difference printed as the reference's own noise.
    PatchReference bref;
    {
        double t1 = now();
        auto solve_at = [&](int rays, uint64_t seed, RunResult& r) {
            RunOptions ro;
            ro.settings = base;
            ro.settings.rays_per_patch = rays;
            ro.settings.sensor_rays = 512;
            ro.settings.tolerance = 1e-6;
            ro.settings.seed = seed;
            run_pipeline(scene, ro, r);
        };
        // The patch count first, from the mesher alone.
        MeshingOptions mo;
        mo.max_patch_area = base.max_patch_area;
        const size_t patches = mesh_scene(scene, mo).size();
        if (furnace) {
            RunResult a;
            solve_at(64, 1, a);
            bref.area = a.mesh.area;
            const Material& m = scene.materials[0];
            bref.reflected.assign(a.mesh.size(),
                                  Rgb(m.exitance.r * m.reflectance.r / (1 - m.reflectance.r),
                                      m.exitance.g * m.reflectance.g / (1 - m.reflectance.g),
                                      m.exitance.b * m.reflectance.b / (1 - m.reflectance.b)));
        } else {
            int rays = int(std::clamp(2e8 / double(patches), 4096.0, 16384.0)) / 2;
            // Seeds apart from the runs' own (base.seed): a run must not share its rays with its
            // reference.
            std::vector<Rgb> ra, rb;
            {
                RunResult a;
                solve_at(rays, base.seed + 1000, a);
                bref.area = a.mesh.area;
                ra = reflected_part(a);
            }
            {
                RunResult b;
                solve_at(rays, base.seed + 2000, b);
                rb = reflected_part(b);
            }
            bref.reflected.resize(ra.size());
            for (size_t i = 0; i < ra.size(); ++i) bref.reflected[i] = (ra[i] + rb[i]) * 0.5;
            std::printf(
                "%s: patch reference = two solves at %d rays per patch, %.1f s; its own noise "
                "about %.4f rel "
                "RMS\n",
                name.c_str(), rays, now() - t1, 0.5 * rel_rms(ra, rb, &bref.area));
        }
    }
    {
        std::ofstream f(c.out + "/reference-" + name + ".txt");
        f.precision(9);
        f << "# sensor irradiance R G B (W/m2), in the order of sensors.csv: the reference of "
             "bench effort\n";
        for (const Rgb& v : ref) f << v.r << " " << v.g << " " << v.b << "\n";
    }
    std::vector<Point> pts;
    // Effort by patch size at the default rays, then by rays at the default size.
    for (double f : {4.0, 2.0, 1.0, 0.5, 0.25}) {
        if (name == "fzk-haus" && f < 0.5) continue;  // 200k patches: see `radsim bench scaling`
        Settings st = base;
        st.max_patch_area = base.max_patch_area * f;
        char eff[64];
        std::snprintf(eff, sizeof eff, "area %g m2", st.max_patch_area);
        record(c, name, run_radsim(scene, st, "patch size", eff, ref, bref), pts);
    }
    const bool big = name == "fzk-haus";  // 50k patches, 597 sensors: the longest runs are left out
    for (int rays : {64, 256, 1024, 4096}) {
        if (big && rays > 1024) continue;
        Settings st = base;
        st.rays_per_patch = rays;
        st.sensor_rays = std::max(512, 2 * rays);
        char eff[64];
        std::snprintf(eff, sizeof eff, "rays %d/%d", rays, st.sensor_rays);
        record(c, name, run_radsim(scene, st, "rays", eff, ref, bref), pts);
    }
    // The defaults that --tolerance chooses (solvers/effort.h), the curve a user gets.
    for (double tol : {1e-2, 3e-3, 1e-3, 1e-4}) {
        Settings st = base;
        st.tolerance = tol;
        char eff[64];
        std::snprintf(eff, sizeof eff, "tolerance %g", tol);
        record(c, name, run_radsim(scene, st, "tolerance", eff, ref, bref), pts);
    }
    for (SolverMethod method : kSolverMethods) {
        const char* solver = solver_name(method);
        Settings st = base;
        st.solver = method;
        record(c, name,
               run_radsim(scene, st, std::string("solver ") + solver, "default", ref, bref), pts);
    }
    if (!furnace && !c.radiance.empty()) {
        std::string dir = c.out + "/radiance-" + name;
        ::mkdir(dir.c_str(), 0777);
        write_radiance_scene(scene, dir + "/scene.rad");
        write_radiance_sensors(scene, dir + "/sensors.pts");
        for (const RadianceEffort& e : kRadianceLadder) {
            if (big && e.ab > 6) continue;
            Point p;
            if (!run_radiance(c, dir, e, n, ref, p)) {
                std::printf("%s: Radiance failed at %s (see %s)\n", name.c_str(), e.label,
                            dir.c_str());
                break;
            }
            record(c, name, p, pts);
        }
        if (!pts.empty() && pts.back().program == "radiance")
            std::printf(
                "%s: Radiance's longest run (%s) against the path-traced reference: rel RMS %.4f, "
                "max %.4f "
                "(the two independent estimators agree to that)\n",
                name.c_str(), pts.back().effort.c_str(), pts.back().rms, pts.back().max);
    }
    chart(c, name, pts);
    // The figure users ask for: for each Radiance run, the cheapest radsim run
    // at least as accurate, and the ratio of their times.
    if (!furnace && !c.radiance.empty())
        for (const Point& rad : pts) {
            if (rad.program != "radiance") continue;
            const Point* rs = cheapest_within(pts, "radsim", rad.rms);
            if (rs)
                std::printf(
                    "%s: Radiance %s %.4f in %.2f s; radsim %s %.4f in %.2f s: %.3g of Radiance's "
                    "time\n",
                    name.c_str(), rad.effort.c_str(), rad.rms, rad.seconds, rs->effort.c_str(),
                    rs->rms, rs->seconds, rs->seconds / rad.seconds);
        }
}

}  // namespace

int bench_effort(const std::string& out, const std::string& radiance_dir,
                 const std::vector<std::string>& scenes) {
    Ctx c;
    c.out = out;
    c.radiance = find_radiance(radiance_dir);
    if (!radiance_dir.empty() && c.radiance != radiance_dir)
        throw InputError(
            "radsim bench: --radiance " + radiance_dir +
            ": no rtrace there (bash scripts/install-radiance.sh prints the directory)");
    if (c.radiance.empty())
        std::printf(
            "Radiance not found (--radiance DIR, $RADSIM_RADIANCE, or bash "
            "scripts/install-radiance.sh): "
            "radsim only\n");
    else
        std::printf("Radiance: %s\n", c.radiance.c_str());
    c.csv.open(out + "/effort.csv");
    c.csv << "scene,program,method,effort,patches,seconds,rays,memory_mb,sensor_rel_rms,sensor_rel_"
             "max,"
             "radiosity_rel_rms\n";
    std::printf("%-12s %-9s %-20s %-18s %8s %9s %12s %8s %9s %9s %9s\n", "scene", "program",
                "method", "effort", "patches", "seconds", "rays", "mem_MB", "E_relrms", "E_relmax",
                "B_relrms");
    std::string data = bundled_scene_path();
    data = data.substr(0, data.rfind("/cornell-box/"));
    for (const std::string& s : scenes) bench_scene(c, data, s);
    std::printf("wrote %s/effort.csv\n", out.c_str());
    return 0;
}

}  // namespace radsim
