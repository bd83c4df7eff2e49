// The sensors' own error estimate (interface.md: `--tolerance` is the target
// relative error of the answer, and radsim reports its own estimate of it).
//
// A sensor's irradiance has two errors:
//  - the gather's noise, whose standard error sigma the gather measures
//    (SensorReading::std_error, stratified_gather.h);
//  - the error of the solution it gathers: the patch-constant radiosity's
//    discretisation and the form factors' noise.
// The second is measured by Richardson's comparison (Richardson 1911; the
// mesh-halving error estimate of finite elements): the same solve on patches
// of 4x the area (edges 2x as long) with an independent seed. With the
// solution's error at a point of order h^p, E_h - E_2h = (2^p - 1) e_h, so
// for any p >= 1 the difference d = E_h - E_2h is at least the fine error
// e_h: taken as e_h, it errs high where the light is smooth (p = 2 there:
// 3x) and is about right along shadow edges (p = 1).
//
// d also holds both gathers' noise, independent, of variance
// sigma_h^2 + sigma_2h^2. Per point, s^2 = d^2 - sigma_h^2 - sigma_2h^2 is
// then an unbiased but noisy estimate of d's own part; its mean over a set's
// points (relative to each reading, points dimmer than 1e-3 of the set's
// brightest left out) is b^2, a set-wide floor for the points whose own
// difference came out small by chance. A point's bound is
//     u = sqrt(4 sigma_h^2 + max(b^2 Y^2, s^2)):
// two standard errors of its own gather's noise (about 95%) and the
// solution's error as the difference says it, larger at a point whose
// difference says more (one by a shadow edge). Both solves stop at the same
// relative residual r, whose error they share and d cannot see: with rho_max
// the largest reflectance, the error it leaves is at most r / (1 - rho_max)
// of the emitted power (the Neumann series' bound), added to u as that part
// of each reading, u += Y r / (1 - rho_max). Measured, it is 2-5x the true
// error (tests/test_error_estimate.cpp against exact answers; `radsim bench
// sensors` counts how often the truth lies inside it, docs/accuracy.md).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "solvers/sensors/sensors.h"

namespace radsim {

class Scene;
struct RunOptions;
struct RunResult;

struct SetErrorEstimate {
    size_t points = 0;            // judged: not inside a solid, not dark
    double solution_rel = 0;      // b: the solution's part, pooled (relative)
    double gather_rel_rms = 0;    // RMS of the gather's relative standard error
    double bound_rel_median = 0;  // of the judged points' u / Y
    double bound_rel_max = 0;
};

struct SensorErrorEstimate {
    bool estimated = false;
    double solver_rel = 0;  // r / (1 - rho_max), in every bound
    // refine_to_target: the target (the tolerance, not below kMinTarget),
    // whether every set's median bound meets it, the finer meshes solved to
    // meet it, and why that ended: "met", "patch_budget", "memory",
    // "not_converged", "levels", or "not_refined" (with --refine, whose
    // passes make their own mesh). With a checkpoint, only the first mesh's
    // solve is kept in it.
    double target_rel = 0;
    bool met = false;
    int levels = 0;
    std::string stopped;
    double coarse_patch_area = 0;  // m², of the comparison solve
    size_t coarse_patches = 0;
    double seconds = 0;
    // Why it was asked for and not made (its coarser solve reached a limit);
    // empty otherwise.
    std::string skipped;
    std::vector<SetErrorEstimate> sets;
    // Per set and point: u, in the readings' luminance units (W/m²; lux =
    // kLuminousEfficacy u); NaN where the point is inside a solid.
    std::vector<std::vector<double>> bound;
};

// The estimate from the readings of the solve (fine) and of its comparison
// on coarser patches (coarse), set by set and point by point alike, and the
// solver's part of the error (solver_rel, above).
SensorErrorEstimate combine_sensor_error(const std::vector<std::vector<SensorReading>>& fine,
                                         const std::vector<std::vector<SensorReading>>& coarse,
                                         double solver_rel = 0);

// Solves `scene` again on patches of 4x r's area (its rays per patch, its
// sensor options, an independent seed) and fills r.error_estimate. For the
// uniform mesh, stored or matrix-free, with sensors. The hierarchical mesh's
// twin is its hierarchy at twice the tolerance with leaves of up to 4x the
// resolution area (RunOptions::hierarchy_coarsening): the hierarchy's error
// at a point goes as its tolerance (the oracle's bound on each link's
// transfer, Hanrahan, Salzman & Aupperle 1991) and its resolved leaves' as
// the uniform mesh's, so the difference is at least the finer run's error
// by the same argument.
void estimate_sensor_error(const Scene& scene, const RunOptions& opt, RunResult& r);

// The tolerance as the answer's target (interface.md): while a sensor set's
// median bound is above it, the scene is solved again on patches of a
// quarter of the area (the run before is the comparison's coarser twin,
// so each level costs one solve), up to kRefineLevels finer meshes and
// kRefinePatches patches; r takes the last (adopt_run). Needs the estimate.
constexpr int kRefineLevels = 2;
constexpr double kRefinePatches = 100000;
// The hierarchical mesh (its finer run: half the tolerance, a quarter of the
// resolution area): up to this many leaves.
constexpr double kRefineLeaves = 1000000;
void refine_to_target(const Scene& scene, const RunOptions& opt, RunResult& r);

}  // namespace radsim
