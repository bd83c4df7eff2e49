// Sensor readings against path tracing, shared by the daylight and glazing
// tests: each point of a scene's first sensor set against
// path_traced_irradiance (the sky and luminaires of the run, `paths` paths,
// seeds seed + k).
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/photometry.h"
#include "pipeline/pipeline.h"
#include "solvers/views/path_tracer.h"

namespace radsim::test {

// Within 3 of the reference's standard errors and `rel` of it.
inline void expect_path_traced(const Scene& s, const RunResult& r, int paths, uint64_t seed,
                               double rel) {
    RenderOptions ro;
    ro.sky = r.sky.get();
    ro.luminaires = r.point_lights.get();
    for (size_t k = 0; k < s.sensor_sets[0].points.size(); ++k) {
        const SensorPoint& p = s.sensor_sets[0].points[k];
        double var = 0;
        const double y = luminance_y(path_traced_irradiance(*r.geometry, p.position, p.normal,
                                                            paths, seed + k, ro, nullptr, &var));
        const double se = std::sqrt(var / paths), got = luminance_y(r.sensors[0][k].total());
        std::printf("point %zu: solve %.5g lx, path %.5g +- %.2g (%+.2f%%)\n", k,
                    got * kLuminousEfficacy, y * kLuminousEfficacy, se * kLuminousEfficacy,
                    100 * (got - y) / y);
        EXPECT_NEAR(got, y, 3 * se + rel * y) << "point " << k;
    }
}

}  // namespace radsim::test
