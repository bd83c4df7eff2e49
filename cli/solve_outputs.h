// What `radsim solve` writes of a run (interface.md, "Output files"): made
// once, then written as a whole set. The command line and the Python module
// (python/) share it, so that both write the same bytes.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "core/scene.h"
#include "pipeline/pipeline.h"

namespace radsim {

struct SolveOutputs {
    std::string sensors_csv;
    nlohmann::json report;  // report.json
    std::string fingerprint;
};

// The scene's light is the sky's alone (no sun's beam, no electric light):
// its sensors have a daylight factor (CIE 171:2006, 5.9).
bool daylight_only(const Scene& scene);

// t_load and total: seconds spent loading the scene and in the whole run.
// Throws when a result is not finite (a bug: nothing is written).
SolveOutputs solve_outputs(const Scene& scene, const RunResult& r, double t_load, double total);

// Creates `dir` if need be and writes sensors.csv, patches.vtp, the sensor
// sets' VTK files, report.json and report.html there, staged and renamed into
// place whole, with the stale files of earlier runs removed; solution.radsim
// (pipeline/stored_solution.h) and, with `reuse_file`, reuse.radsim
// (pipeline/reuse_file.h) among them, or, when `cache` is given, into that
// directory (created), after the set.
void write_solve_outputs(const Scene& scene, const RunResult& r, const SolveOutputs& outputs,
                         const std::string& dir, const std::string& cache = "",
                         bool reuse_file = true);

}  // namespace radsim
