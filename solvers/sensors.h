// Irradiance at free-floating sensor points (interface.md, sensors.csv):
// direct light from the emitters by the closed-form point-to-polygon factor
// times a visibility fraction, plus the light reflected by the patches,
// gathered with cosine-distributed rays into the radiosity solution (or, where
// nothing can occlude, summed exactly with the point-to-patch factors).
#pragma once
#include <vector>

#include "core/scene.h"
#include "solvers/radiosity_solver.h"
#include "solvers/scene_geometry.h"

namespace radsim {

struct SensorOptions {
    int gather_rays = 2048;
    int visibility_rays = 32;  // shadow rays per emitter region (x2), and per patch in a penumbra
    uint64_t seed = 1;
    bool shaft_culling = true;  // no shadow rays where nothing enters a point's shaft to a luminaire
};

struct SensorReading {
    Rgb direct, indirect;
    Rgb total() const { return direct + indirect; }
};

// One vector per sensor set, in scene order.
std::vector<std::vector<SensorReading>> compute_sensors(const SceneGeometry& geo, const std::vector<SensorSet>& sets,
                                                        const std::vector<Rgb>& radiosity, const SensorOptions& opt,
                                                        size_t* rays = nullptr);

}  // namespace radsim
