// How many rays radsim spends when the scene and the command line leave it
// open: the cheapest settings on the Pareto front measured by
// `radsim bench effort` (sensor irradiance error against time, on the Cornell
// box, the office, the two rooms and the FZK-Haus; docs/performance.md). The
// requested --tolerance is read as the sensor accuracy wanted:
//   tolerance >= 1e-2:  64 hemisphere rays per patch, 512 per sensor point —
//                       measured at most 1.0% relative RMS, 3-22x faster;
//   tolerance >= 3e-3: 256 rays per patch, 512 per sensor point — at most
//                       0.3%, within 0.03% of the finest settings, 1.6-7x faster;
//   smaller:           rays per patch from the patch count (an 8M-ray budget,
//                       512 to 4096 per patch) and 2048 per sensor point (more
//                       where the gather is noisy: effort_sensor_gather).
// The solver's own stopping test (relative residual and energy balance) is
// unaffected: it converges to the tolerance of the system it is given.
#pragma once
#include <algorithm>
#include <cstddef>

#include "solvers/radiosity/form_factors.h"
#include "solvers/sensors/sensors.h"

namespace radsim {

inline int effort_rays_per_patch(double tolerance, size_t patches) {
    if (tolerance >= 1e-2) return 64;
    if (tolerance >= 3e-3) return 256;
    return default_rays_per_patch(patches);
}

inline int effort_sensor_rays(double tolerance) { return tolerance >= 3e-3 ? 512 : 2048; }

// The sensors' gather: effort_sensor_rays at least, and up to 16 times that
// where the gathered part's standard error is above the tolerance (at least
// 0.3%) of the point's irradiance: points lit only indirectly through a small
// opening need many more rays than the rest.
inline void effort_sensor_gather(double tolerance, SensorOptions& s) {
    s.gather_rays = effort_sensor_rays(tolerance);
    s.max_gather_rays = 16 * s.gather_rays;
    s.gather_rel_error = std::max(tolerance, 3e-3);
}

}  // namespace radsim
