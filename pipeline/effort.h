// What radsim spends when the scene and the command line leave it open.
// `--tolerance` (settings "tolerance") is the target relative error of the
// answer (interface.md), 1% unless given. From it:
//   - the solver stops at a relative residual of a hundredth of it (1e-4 at
//     the default), so that its part of the error is small beside the rest
//     (its bound, r / (1 - rho_max), is in every error estimate);
//   - the form factors' rays per patch: the cheapest settings on the Pareto
//     front of `radsim bench effort` (sensor error against time, on the
//     Cornell box, the office, the two rooms and the FZK-Haus;
//     docs/performance.md): at a target of 10% or more 64 rays per patch
//     (measured at most 1.0% relative RMS, 3-22x faster than the finest), at
//     3% or more 256 (at most 0.3%), below that from the patch count (an
//     8M-ray budget, 512 to 4096 per patch: the default's);
//   - the sensors' gather: 512 rays per point at a target of 3% or more, else
//     2048, and more where the gathered part's standard error stays above
//     0.3 of the target (at least 0.1%): effort_sensor_gather;
//   - with the error estimate, the patches: the solve refines its mesh
//     (pipeline/error_estimate.h) until each sensor set's median error bound
//     is within the target, not below kMinTarget.
#pragma once
#include <algorithm>
#include <cstddef>

#include "core/scene.h"
#include "solvers/radiosity/form_factors.h"
#include "solvers/sensors/sensors.h"

namespace radsim {

constexpr double kDefaultTarget = 1e-2;
// The finest target the mesh is refined for: the links' and the sensors'
// Monte Carlo is not measured finer than 0.1%.
constexpr double kMinTarget = 1e-3;

// The answer's target relative error: the tolerance (1e-2 by default).
inline double target_error(const Settings& s) { return s.tolerance; }

// The solver's stopping residual for a target.
inline double solver_residual(double target) { return target / 100; }

inline int effort_rays_per_patch(double target, size_t patches) {
    if (target >= 1e-1) return 64;
    if (target >= 3e-2) return 256;
    return default_rays_per_patch(patches);
}

inline int effort_sensor_rays(double target) { return target >= 3e-2 ? 512 : 2048; }

// The sensors' gather: effort_sensor_rays at least, and up to 16 times that
// where the gathered part's standard error is above 0.3 of the target (at
// least 0.1%) of the point's irradiance: points lit only indirectly through a
// small opening need many more rays than the rest.
inline void effort_sensor_gather(double target, SensorOptions& s) {
    s.gather_rays = effort_sensor_rays(target);
    s.max_gather_rays = 16 * s.gather_rays;
    s.gather_rel_error = std::max(0.3 * target, 1e-3);
}

}  // namespace radsim
