// Helpers shared by the `radsim bench` programs: clocks, error measures,
// path-traced sensor references, peak memory, and running another program
// (Radiance) with its time and memory.
#pragma once
#include <string>
#include <vector>

#include "core/scene.h"
#include "solvers/geometry/scene_geometry.h"
#include "solvers/sensors/sensors.h"

namespace radsim::bench {

double now();  // seconds, steady clock

// sqrt(sum w (Y(a)-Y(ref))² / sum w Y(ref)²), on the luminance Y.
double rel_rms(const std::vector<Rgb>& a, const std::vector<Rgb>& ref,
               const std::vector<double>* w = nullptr);
// Largest |Y(a)-Y(ref)|/Y(ref) over points brighter than 1e-3 of the brightest reference.
double rel_max(const std::vector<Rgb>& a, const std::vector<Rgb>& ref);

// Irradiance at every sensor point by path tracing (independent of the
// radiosity solution), with the scene's luminaires and sky: the reference
// for rooms without a closed form.
// Polls the stop flag between points (throws Interrupted, core/error.h).
std::vector<Rgb> reference_sensors(const SceneGeometry& geo, const Scene& scene, int samples,
                                   uint64_t seed = 77);
std::vector<Rgb> flatten(const std::vector<std::vector<SensorReading>>& s);

// A benchmark's scene argument: a bundled scene's name (a folder of `data`),
// or the path of a scene file, named by its folder (bench/scenes/NAME/scene.json).
std::string bench_scene_file(const std::string& data, const std::string& scene);
std::string bench_scene_name(const std::string& scene);

// Peak resident memory of this process since the last reset (Linux VmHWM;
// reset through /proc/self/clear_refs). Bytes; 0 where unavailable. The reset
// returns the resident memory at that moment, so that a run's own memory is
// peak_memory_bytes() - reset_peak_memory().
double reset_peak_memory();
double peak_memory_bytes();

struct ProcessResult {
    int status = -1;     // exit status, or -1 when it could not start or was killed
    double seconds = 0;  // wall time
    double max_rss = 0;  // bytes, the largest of the process and its children
};
// Runs argv[0] (looked up in PATH) with stdin and stdout redirected to files
// ("" leaves them alone) and `env` ("NAME=value") added to the environment.
// A stop request (SIGINT/SIGTERM) is passed on to the program, and throws
// Interrupted once it has ended.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& stdin_path,
                          const std::string& stdout_path, const std::vector<std::string>& env = {});

// Every length of `scene` times f: polygons, sensor points, cameras,
// luminaires' positions and openings, and a given max_patch_area (x f^2).
// Exitance stays and a luminaire's candela go as f^2, so the illuminance
// of every source is unchanged: the same building at another scale.
void scale_scene(Scene& scene, double f);

// Ordinary least squares slope of log(y) on log(x): the cost exponent.
double loglog_slope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace radsim::bench
