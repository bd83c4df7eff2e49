#include "bench/bench_util.h"

#include <fcntl.h>
#include <malloc.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include "core/error.h"
#include "core/photometry.h"
#include "solvers/lights/point_lights.h"
#include "solvers/views/path_tracer.h"

extern char** environ;

namespace radsim::bench {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

double rel_rms(const std::vector<Rgb>& a, const std::vector<Rgb>& ref,
               const std::vector<double>* w) {
    double num = 0, den = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        double wi = w ? (*w)[i] : 1.0;
        double d = luminance_y(a[i]) - luminance_y(ref[i]);
        num += wi * d * d;
        den += wi * luminance_y(ref[i]) * luminance_y(ref[i]);
    }
    return den > 0 ? std::sqrt(num / den) : 0;
}

double rel_max(const std::vector<Rgb>& a, const std::vector<Rgb>& ref) {
    double top = 0, mx = 0;
    for (const Rgb& r : ref) top = std::max(top, luminance_y(r));
    for (size_t i = 0; i < a.size(); ++i) {
        double r = luminance_y(ref[i]);
        if (r > 1e-3 * top && r > 0) mx = std::max(mx, std::fabs(luminance_y(a[i]) - r) / r);
    }
    return mx;
}

std::vector<Rgb> reference_sensors(const SceneGeometry& geo, const Scene& scene, int samples,
                                   uint64_t seed) {
    std::vector<Rgb> out;
    RenderOptions po;
    // The scene's luminaires and sky light the paths as they light the solve.
    std::unique_ptr<PointLights> lights;
    std::unique_ptr<Sky> sky;
    if (!scene.luminaires.empty()) {
        lights = std::make_unique<PointLights>(scene.luminaires, geo);
        po.luminaires = lights.get();
    }
    if (scene.sky) {
        sky = std::make_unique<Sky>(*scene.sky);
        po.sky = sky.get();
    }
    size_t k = 0;
    for (auto& set : scene.sensor_sets)
        for (auto& p : set.points) {
            check_stop();
            out.push_back(
                path_traced_irradiance(geo, p.position, p.normal, samples, seed + k++, po));
        }
    return out;
}

namespace {
bool is_scene_path(const std::string& s) {
    return s.find('/') != std::string::npos ||
           (s.size() > 5 && s.compare(s.size() - 5, 5, ".json") == 0);
}
}  // namespace

std::string bench_scene_file(const std::string& data, const std::string& scene) {
    return is_scene_path(scene) ? scene : data + "/" + scene + "/scene.json";
}

std::string bench_scene_name(const std::string& scene) {
    if (!is_scene_path(scene)) return scene;
    std::string dir = scene.substr(0, scene.rfind('/') == std::string::npos ? 0 : scene.rfind('/'));
    const size_t slash = dir.rfind('/');
    return dir.empty() ? scene : dir.substr(slash == std::string::npos ? 0 : slash + 1);
}

std::vector<Rgb> flatten(const std::vector<std::vector<SensorReading>>& s) {
    std::vector<Rgb> out;
    for (auto& set : s)
        for (auto& r : set) out.push_back(r.total());
    return out;
}

namespace {

double status_field(const std::string& file, const char* key) {
    std::ifstream f(file);
    std::string line;
    const size_t len = std::strlen(key);
    while (std::getline(f, line))
        if (line.compare(0, len, key) == 0) return std::atof(line.c_str() + len) * 1024.0;  // kB
    return 0;
}

double process_rss(pid_t pid) {
    return status_field("/proc/" + std::to_string(pid) + "/status", "VmRSS:");
}

}  // namespace

double reset_peak_memory() {
    malloc_trim(0);  // give freed heap back first, or it counts towards the next run
    {
        // "5" resets the peak RSS (VmHWM) to the current RSS (Linux >= 4.0).
        std::ofstream f("/proc/self/clear_refs");
        if (f) f << "5";
    }
    return status_field("/proc/self/status", "VmRSS:");
}

double peak_memory_bytes() { return status_field("/proc/self/status", "VmHWM:"); }

ProcessResult run_process(const std::vector<std::string>& argv, const std::string& stdin_path,
                          const std::string& stdout_path, const std::vector<std::string>& env) {
    ProcessResult res;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    if (!stdin_path.empty())
        posix_spawn_file_actions_addopen(&fa, 0, stdin_path.c_str(), O_RDONLY, 0);
    if (!stdout_path.empty())
        posix_spawn_file_actions_addopen(&fa, 1, stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                         0644);
    std::vector<std::string> envs(env);
    for (char** e = environ; *e; ++e) envs.emplace_back(*e);
    std::vector<char*> cargv, cenv;
    for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
    cargv.push_back(nullptr);
    for (const auto& e : envs) cenv.push_back(const_cast<char*>(e.c_str()));
    cenv.push_back(nullptr);
    double t0 = now();
    pid_t pid = 0;
    int rc = posix_spawnp(&pid, cargv[0], &fa, nullptr, cargv.data(), cenv.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
        std::fprintf(stderr, "radsim bench: cannot run %s: %s\n", argv[0].c_str(),
                     std::strerror(rc));
        return res;
    }
    // Peak memory: sum of the resident sets of the process and its children
    // (rtrace -n forks workers), sampled every 10 ms. wait4's ru_maxrss would
    // not do: a spawned child inherits the parent's high-water mark at exec.
    int status = 0;
    for (;;) {
        pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid || (w < 0 && errno != EINTR)) break;
        if (int sig = stop_signal()) {  // stop the child with us, then report the stop
            ::kill(pid, sig);
            while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
            }
            check_stop();
        }
        double rss = process_rss(pid);
        std::ifstream kids("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) +
                           "/children");
        for (long c; kids >> c;) rss += process_rss(pid_t(c));
        res.max_rss = std::max(res.max_rss, rss);
        ::usleep(10000);
    }
    res.seconds = now() - t0;
    res.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return res;
}

void scale_scene(Scene& scene, double f) {
    for (InputPolygon& p : scene.polygons)
        for (Vec3& v : p.vertices) v = v * f;
    for (SensorSet& s : scene.sensor_sets) {
        for (SensorPoint& p : s.points) p.position = p.position * f;
        s.origin = s.origin * f;
        s.u = s.u * f;
        s.v = s.v * f;
    }
    for (Camera& c : scene.cameras) c.eye = c.eye * f, c.target = c.target * f;
    // A luminaire's opening scales with the scene and its candela by f², so
    // that the illuminance it gives stays as it was (with the file's own
    // opening a 4 cm room at x0.01 held luminaires of 60 cm: near field
    // everywhere, minutes of area-source sampling).
    for (Luminaire& l : scene.luminaires) {
        l.position = l.position * f;
        if (!l.web) continue;
        auto web = std::make_shared<PhotometricWeb>(*l.web);
        web->width *= f;
        web->length *= f;
        web->height *= f;
        for (double& cd : web->candela) cd *= f * f;
        web->lamp_lumens *= f * f;
        l.web = std::move(web);
    }
    scene.settings.max_patch_area *= f * f;
}

double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        if (x[i] <= 0 || y[i] <= 0) continue;
        double lx = std::log(x[i]), ly = std::log(y[i]);
        n += 1, sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
    }
    double d = n * sxx - sx * sx;
    return n >= 2 && d > 0 ? (n * sxy - sx * sy) / d : 0;
}

}  // namespace radsim::bench
