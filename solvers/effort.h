// How many rays radsim spends when the scene and the command line leave it
// open: the cheapest settings on the Pareto front measured by
// `radsim bench effort` (sensor irradiance error against time, on the Cornell
// box, the office, the two rooms and the FZK-Haus; README, "Accuracy and
// speed, measured"). The requested --tolerance is read as the sensor accuracy
// wanted:
//   tolerance >= 1e-2:  64 hemisphere rays per patch, 512 per sensor point —
//                       measured at most 1.0% relative RMS, 3-22x faster;
//   tolerance >= 3e-3: 256 rays per patch, 512 per sensor point — at most
//                       0.3%, within 0.03% of the finest settings, 1.6-7x faster;
//   smaller:           rays per patch from the patch count (an 8M-ray budget,
//                       512 to 4096 per patch) and 2048 per sensor point; finer
//                       than the references of the bench can tell apart.
// The solver's own stopping test (relative residual and energy balance) is
// unaffected: it converges to the tolerance of the system it is given.
#pragma once
#include <cstddef>

#include "solvers/form_factors.h"

namespace radsim {

inline int effort_rays_per_patch(double tolerance, size_t patches) {
    if (tolerance >= 1e-2) return 64;
    if (tolerance >= 3e-3) return 256;
    return default_rays_per_patch(patches);
}

inline int effort_sensor_rays(double tolerance) { return tolerance >= 3e-3 ? 512 : 2048; }

}  // namespace radsim
